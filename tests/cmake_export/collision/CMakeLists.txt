# A project outside obspace that uses it as a collision layer only: the component `collision`
# must configure and link without LibTorch, Box2D or yaml-cpp (tests/install_consume.sh checks).
cmake_minimum_required(VERSION 3.25)
project(obspace_collision_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(obspace 0.4 REQUIRED COMPONENTS collision)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE obspace::collision)
