lincov_mc_add_test(app_cli_test SOURCES validate_cli_test.cpp commands_cli_test.cpp campaign_cli_test.cpp
                   DEPS nlohmann_json::nlohmann_json lincov_mc::montecarlo
                   SLOW "CampaignCli.*:CommandsCli.Compare*:CommandsCli.ShardsMerge*:CommandsCli.LincovRunsTheStudy*:CommandsCli.Plan*")
add_dependencies(app_cli_test lincov-mc)

# Every documented class of bad input and bad option through every command (exit 2, nothing
# written).
lincov_mc_add_test(app_bad_input_test SOURCES bad_input_cli_test.cpp)
add_dependencies(app_bad_input_test lincov-mc)

# The closed-loop part of check-jacobians (compiled from the app's source).
lincov_mc_add_test(app_check_jacobians_test
  SOURCES check_jacobians_test.cpp ${PROJECT_SOURCE_DIR}/app/check_jacobians.cpp
  DEPS lincov_mc::systems)
target_include_directories(app_check_jacobians_test PRIVATE ${PROJECT_SOURCE_DIR}/app)

# The [study] sweep of `lincov` (compiled from the app's sources) on example_b_short.toml.
lincov_mc_add_test(app_study_test
  SOURCES study_test.cpp ${PROJECT_SOURCE_DIR}/app/study.cpp
          ${PROJECT_SOURCE_DIR}/app/system_factory.cpp
  DEPS lincov_mc::systems lincov_mc::lincov lincov_mc::validation fmt::fmt
       nlohmann_json::nlohmann_json
  SLOW "Study.*")
target_include_directories(app_study_test PRIVATE ${PROJECT_SOURCE_DIR}/app)
