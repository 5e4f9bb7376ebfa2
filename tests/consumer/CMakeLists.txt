# Installs lincov-mc into a scratch prefix and builds a tiny outside project against it with
# find_package(lincov_mc): the exported CMake package works as documented in README.
add_test(NAME consumer_find_package
  COMMAND ${CMAKE_COMMAND}
    -DLINCOV_MC_BUILD_DIR=${PROJECT_BINARY_DIR}
    -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/project
    -DSCRATCH_DIR=${CMAKE_CURRENT_BINARY_DIR}/scratch
    -P ${CMAKE_CURRENT_SOURCE_DIR}/run_consumer.cmake)
set_tests_properties(consumer_find_package PROPERTIES TIMEOUT 600 LABELS slow)
