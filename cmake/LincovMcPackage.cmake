# Installs and exports the CMake package: find_package(lincov_mc) then link lincov_mc::core etc.
include(CMakePackageConfigHelpers)
set(LINCOV_MC_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/lincov_mc)
install(EXPORT lincov_mc_targets NAMESPACE lincov_mc:: DESTINATION ${LINCOV_MC_CMAKE_DIR})
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/lincov_mcConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/lincov_mcConfig.cmake INSTALL_DESTINATION ${LINCOV_MC_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/lincov_mcConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/lincov_mcConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/lincov_mcConfigVersion.cmake
              ${CMAKE_CURRENT_LIST_DIR}/FindRandom123.cmake
        DESTINATION ${LINCOV_MC_CMAKE_DIR})
