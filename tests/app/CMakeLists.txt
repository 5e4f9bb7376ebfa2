lincov_mc_add_test(app_cli_test SOURCES validate_cli_test.cpp commands_cli_test.cpp campaign_cli_test.cpp
                   budget_cli_test.cpp
                   campaign_command_test.cpp
                   DEPS nlohmann_json::nlohmann_json lincov_mc::montecarlo
                   SLOW "CampaignCli.*:CampaignCommand.AnInterrupted*:CommandsCli.Compare*:CommandsCli.ShardsMerge*:CommandsCli.LincovRunsTheStudy*:CommandsCli.Plan*")
add_dependencies(app_cli_test lincov-mc)

# Every documented class of bad input and bad option through every command (exit 2, nothing
# written).
lincov_mc_add_test(app_bad_input_test SOURCES bad_input_cli_test.cpp)
add_dependencies(app_bad_input_test lincov-mc)

# `lincov-mc sweep` (docs/sweeps.md): points against lincov runs, threads, 2-D, bad input, plan.
# The plan sweeps on example_a (4 plans) take about 4 s on 2 busy cores: every case is fast.
lincov_mc_add_test(app_sweep_cli_test SOURCES sweep_cli_test.cpp DEPS nlohmann_json::nlohmann_json)
add_dependencies(app_sweep_cli_test lincov-mc)

# The closed-loop part of check-jacobians (compiled from the app's source).
lincov_mc_add_test(app_check_jacobians_test
  SOURCES check_jacobians_test.cpp ${PROJECT_SOURCE_DIR}/app/check_jacobians.cpp
  DEPS lincov_mc::systems)
target_include_directories(app_check_jacobians_test PRIVATE ${PROJECT_SOURCE_DIR}/app)

# The [study] sweep of `lincov` (compiled from the app's sources) on example_b_short.toml.
lincov_mc_add_test(app_study_test
  SOURCES study_test.cpp ${PROJECT_SOURCE_DIR}/app/study.cpp
          ${PROJECT_SOURCE_DIR}/app/system_factory.cpp ${PROJECT_SOURCE_DIR}/app/cli_values.cpp
  DEPS lincov_mc::systems lincov_mc::lincov lincov_mc::validation fmt::fmt
       nlohmann_json::nlohmann_json
  SLOW "Study.*")
target_include_directories(app_study_test PRIVATE ${PROJECT_SOURCE_DIR}/app)

# Monte Carlo and compare under mpirun on localhost with 1, 2 and 3 ranks (docs/campaigns.md).
if(LINCOV_MC_HAVE_MPI)
  lincov_mc_add_test(app_mpi_test SOURCES mpi_cli_test.cpp
                     DEPS nlohmann_json::nlohmann_json lincov_mc::montecarlo LABELS mpi
                     SLOW "MpiCli.AnInterrupted*:MpiCli.Compare*:MpiCli.Campaign*")
  target_compile_definitions(app_mpi_test PRIVATE LINCOV_MC_MPIEXEC="${MPIEXEC_EXECUTABLE}")
  add_dependencies(app_mpi_test lincov-mc)
endif()

# docs/campaigns.md's Slurm batch scripts on a single-node Slurm started on localhost
# (skipped, status 77, without slurm-wlm, munge or root).
if(LINCOV_MC_HAVE_MPI)
  add_test(NAME slurm_batch_scripts
           COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/slurm_test.sh $<TARGET_FILE:lincov-mc>
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(slurm_batch_scripts PROPERTIES LABELS "slurm;slow" SKIP_RETURN_CODE 77)
endif()

# finish_outputs()' provenance stamp: the text path against parsing and writing the file.
lincov_mc_add_test(app_outputs_test SOURCES outputs_test.cpp DEPS lincov_mc_app
                   nlohmann_json::nlohmann_json)
