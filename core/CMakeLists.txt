configure_file(${CMAKE_CURRENT_SOURCE_DIR}/version.hpp.in
               ${CMAKE_CURRENT_BINARY_DIR}/generated/lincov_mc/core/version.hpp @ONLY)
# Ceres is used header-only (ceres/jet.h, in /usr/include): Ceres::ceres is not linked, it would
# pull glog, gflags, SuiteSparse and LAPACK into every binary (NUMERICS.md).
lincov_mc_add_layer(core
  SOURCES
    src/cw.cpp
    src/frames.cpp
    src/state_layout.cpp
    src/jacobian_check.cpp
    src/scenario.cpp
    src/scenario_schema.cpp
    src/closed_loop.cpp
    src/discretization.cpp
    src/atomic_file.cpp
    src/allocator.cpp
    src/text_escape.cpp
  DEPS
    Eigen3::Eigen Boost::boost fmt::fmt tomlplusplus::tomlplusplus)
target_include_directories(lincov_mc_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/generated>)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/generated/lincov_mc/core/version.hpp
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/lincov_mc/core)
