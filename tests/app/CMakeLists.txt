lincov_mc_add_test(app_cli_test SOURCES validate_cli_test.cpp)
add_dependencies(app_cli_test lincov-mc)
