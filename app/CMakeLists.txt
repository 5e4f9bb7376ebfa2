add_executable(lincov-mc main.cpp cli_values.cpp system_factory.cpp check_jacobians.cpp plan_command.cpp
                         report_inputs.cpp study.cpp outputs.cpp)
target_link_libraries(lincov-mc PRIVATE lincov_mc::core lincov_mc::systems lincov_mc::validation
                      CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json)
install(TARGETS lincov-mc EXPORT lincov_mc_targets RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
