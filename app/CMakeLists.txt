add_executable(lincov-mc main.cpp cli_values.cpp system_factory.cpp check_jacobians.cpp plan_command.cpp
                         report_inputs.cpp study.cpp outputs.cpp mpi_run.cpp
                         campaign.cpp)
target_link_libraries(lincov-mc PRIVATE lincov_mc::core lincov_mc::systems lincov_mc::validation
                      CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json)
if(LINCOV_MC_HAVE_MPI)
  target_link_libraries(lincov-mc PRIVATE MPI::MPI_C)
  target_compile_definitions(lincov-mc PRIVATE LINCOV_MC_HAVE_MPI=1)
endif()
install(TARGETS lincov-mc EXPORT lincov_mc_targets RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
