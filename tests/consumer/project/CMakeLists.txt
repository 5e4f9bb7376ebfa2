# A project outside lincov-mc that uses its installed CMake package.
cmake_minimum_required(VERSION 3.22)
project(lincov_mc_consumer LANGUAGES CXX)
find_package(lincov_mc 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE lincov_mc::core)
