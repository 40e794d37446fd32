# A project outside obspace: finds the installed package and plans with its collision layer.
cmake_minimum_required(VERSION 3.25)
project(obspace_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(obspace 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE obspace::planning)
