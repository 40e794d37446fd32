# A project outside obspace that uses the whole package: the learned generator with the installed
# models, and a planning scene (tests/install_consume.sh runs it from a relocated prefix).
cmake_minimum_required(VERSION 3.25)
project(obspace_full_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(obspace 0.4 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE obspace::planning)  # the 0.1 name of obspace::experiments
