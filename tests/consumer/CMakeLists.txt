# Installs lincov-mc into a scratch prefix and builds a tiny outside project against it with
# find_package(lincov_mc), loads a scenario and runs LinCov and a short Monte Carlo through it;
# and imports the installed Python package (docs/python.md).
add_test(NAME consumer_find_package
  COMMAND ${CMAKE_COMMAND}
    -DLINCOV_MC_BUILD_DIR=${PROJECT_BINARY_DIR}
    -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/project
    -DSCRATCH_DIR=${CMAKE_CURRENT_BINARY_DIR}/scratch
    -DSCENARIO=${PROJECT_SOURCE_DIR}/scenarios/translational.toml
    "-DPYTHON_EXECUTABLE=$<$<TARGET_EXISTS:lincov_mc_python>:${Python3_EXECUTABLE}>"
    -DPYTHON_INSTALL_DIR=${LINCOV_MC_PYTHON_INSTALL_DIR}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/run_consumer.cmake)
set_tests_properties(consumer_find_package PROPERTIES TIMEOUT 600 LABELS slow)
