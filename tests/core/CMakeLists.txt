lincov_mc_add_test(core_math_test SOURCES
  rotation_test.cpp frames_test.cpp cw_test.cpp state_layout_test.cpp jacobian_check_test.cpp
  closed_loop_functions_test.cpp)
# The scenario reader with every registered system's schema (systems/): core's shared sections and
# the systems' own.
lincov_mc_add_test(core_scenario_test SOURCES scenario_test.cpp units_test.cpp text_escape_test.cpp
  DEPS lincov_mc::systems_schemas LABELS sanitize)
# The event loop broken and resumed (fly_until, resume_fly) on the linear toy system.
lincov_mc_add_test(core_driver_test SOURCES closed_loop_driver_test.cpp)
