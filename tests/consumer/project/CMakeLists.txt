# A project outside lincov-mc that uses its installed CMake package: the package finds its own
# dependencies (Eigen, Boost, oneTBB, fmt, toml++, nlohmann_json, OpenSSL, HDF5, Ceres, ...).
cmake_minimum_required(VERSION 3.22)
project(lincov_mc_consumer LANGUAGES CXX)
find_package(lincov_mc 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE lincov_mc::systems lincov_mc::lincov lincov_mc::montecarlo)
