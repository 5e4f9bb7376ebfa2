cmake_minimum_required(VERSION 3.22)
project(lincov_mc VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Linear covariance and Monte Carlo analysis of closed-loop spacecraft GN&C")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(LINCOV_MC_BUILD_TESTS "Build the GoogleTest suites" ON)
option(LINCOV_MC_BUILD_BENCH "Build the benchmarks under bench/" ON)
# -march=native is a 3x lever on dense covariance algebra (docs/numerics.md) but brings FMA
# contraction, which changes the last bits between machines. Off by default: results are then
# bit-identical across machines with the same libm.
option(LINCOV_MC_NATIVE "Compile with -march=native (faster, not bit-portable)" OFF)
option(LINCOV_MC_TSAN "Build with ThreadSanitizer" OFF)
option(LINCOV_MC_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
# The libFuzzer target over the scenario reader (tests/fuzz; needs CXX=clang++-14 and
# libclang-rt-14-dev), in a build directory of its own: docs/hardening.md.
option(LINCOV_MC_FUZZ "Build the scenario fuzzer (clang)" OFF)
# The Python module `import lincov_mc` (python/, docs/python.md): AUTO builds it when Debian's
# pybind11-dev and python3-dev are found, ON requires them, OFF skips it.
set(LINCOV_MC_PYTHON AUTO CACHE STRING "Build the Python module: AUTO, ON or OFF")
set_property(CACHE LINCOV_MC_PYTHON PROPERTY STRINGS AUTO ON OFF)
if(LINCOV_MC_SANITIZE AND LINCOV_MC_TSAN)
  message(FATAL_ERROR "LINCOV_MC_SANITIZE and LINCOV_MC_TSAN cannot be combined")
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(LincovMcDependencies)
include(LincovMcLayers)
include(LincovMcWarnings)
include(LincovMcMpi)
set(LINCOV_MC_PIC OFF)  # the libraries are linked into the Python module: position-independent
if(NOT LINCOV_MC_PYTHON STREQUAL "OFF" AND NOT LINCOV_MC_FUZZ)
  # Debian's interpreter (it has numpy and h5py), not another python3 first on PATH.
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python3 3.9 COMPONENTS Interpreter Development.Module)
  if(Python3_FOUND)
    find_package(pybind11 2.10 CONFIG QUIET)
  endif()
  if(Python3_FOUND AND pybind11_FOUND)
    set(LINCOV_MC_PIC ON)
  elseif(LINCOV_MC_PYTHON STREQUAL "ON")
    message(FATAL_ERROR "LINCOV_MC_PYTHON=ON needs pybind11-dev and python3-dev "
                        "(scripts/install-deps.sh)")
  else()
    message(STATUS "Python module: off (pybind11-dev or python3-dev not found)")
  endif()
endif()

add_subdirectory(core)
add_subdirectory(truth)
add_subdirectory(flight)
add_subdirectory(systems)
add_subdirectory(montecarlo)
add_subdirectory(lincov)
add_subdirectory(validation)
add_subdirectory(studies)
add_subdirectory(app)

if(LINCOV_MC_BUILD_TESTS)
  enable_testing()
endif()
if(LINCOV_MC_PIC)
  add_subdirectory(python)  # before tests/: the consumer test imports the installed package
endif()
if(LINCOV_MC_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(LINCOV_MC_BUILD_BENCH)
  add_subdirectory(bench)
endif()

include(LincovMcPackage)
