# The pieces of the command flows (system factory, strict values, study, plan, outputs,
# provenance): one library the command line and the Python module (python/) share.
add_library(lincov_mc_app STATIC cli_values.cpp system_factory.cpp check_jacobians.cpp
                                 plan_command.cpp report_inputs.cpp study.cpp sweep_command.cpp
                                 outputs.cpp run_settings.cpp budget.cpp)
target_include_directories(lincov_mc_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lincov_mc_app PUBLIC lincov_mc::core lincov_mc::systems
                      lincov_mc::validation lincov_mc::studies fmt::fmt
                      nlohmann_json::nlohmann_json)
set_target_properties(lincov_mc_app PROPERTIES POSITION_INDEPENDENT_CODE ${LINCOV_MC_PIC})

# The executable: the command line, the campaign command and the MPI runner (the one file with
# MPI code, docs/campaigns.md).
add_executable(lincov-mc main.cpp mpi_run.cpp campaign.cpp)
target_link_libraries(lincov-mc PRIVATE lincov_mc_app CLI11::CLI11)
if(LINCOV_MC_HAVE_MPI)
  target_link_libraries(lincov-mc PRIVATE MPI::MPI_C)
  target_compile_definitions(lincov-mc PRIVATE LINCOV_MC_HAVE_MPI=1)
endif()
install(TARGETS lincov-mc EXPORT lincov_mc_targets RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
