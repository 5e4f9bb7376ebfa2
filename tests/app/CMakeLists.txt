lincov_mc_add_test(app_cli_test SOURCES validate_cli_test.cpp commands_cli_test.cpp
                   DEPS nlohmann_json::nlohmann_json)
add_dependencies(app_cli_test lincov-mc)
