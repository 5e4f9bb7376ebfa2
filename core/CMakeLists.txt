# The git revision, rewritten at build time only when it changes (cmake/LincovMcRevision.cmake).
add_custom_target(lincov_mc_revision
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR}
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/generated/revision.cpp
          -P ${PROJECT_SOURCE_DIR}/cmake/LincovMcRevision.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/generated/revision.cpp
  COMMENT "git revision")
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/version.hpp.in
               ${CMAKE_CURRENT_BINARY_DIR}/generated/lincov_mc/core/version.hpp @ONLY)
# Ceres is used header-only (ceres/jet.h, in /usr/include): Ceres::ceres is not linked, it would
# pull glog, gflags, SuiteSparse and LAPACK into every binary (docs/numerics.md).
lincov_mc_add_layer(core
  SOURCES
    src/cw.cpp
    src/frames.cpp
    src/state_layout.cpp
    src/jacobian_check.cpp
    src/scenario.cpp
    src/schema.cpp
    src/scenario_schema.cpp
    src/closed_loop.cpp
    src/discretization.cpp
    src/atomic_file.cpp
    src/allocator.cpp
    src/text_escape.cpp
    src/provenance.cpp
    src/output_folder.cpp
    src/campaign_file.cpp
    src/engine_results_json.cpp
    ${CMAKE_CURRENT_BINARY_DIR}/generated/revision.cpp
  DEPS
    Eigen3::Eigen Boost::boost fmt::fmt tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json
    OpenSSL::Crypto)
target_include_directories(lincov_mc_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/generated>)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/generated/lincov_mc/core/version.hpp
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/lincov_mc/core)
add_dependencies(lincov_mc_core lincov_mc_revision)
