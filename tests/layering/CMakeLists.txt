# The layer order (docs/architecture.md, cmake/LincovMcLayers.cmake): no include or link of the
# project's libraries runs up it...
# Any python3 runs the check (standard library only); Debian's first.
find_program(LINCOV_MC_LAYERING_PYTHON NAMES python3 HINTS /usr/bin REQUIRED)
add_test(NAME layering_order
  COMMAND ${LINCOV_MC_LAYERING_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_layering.py ${PROJECT_SOURCE_DIR})
set_tests_properties(layering_order PROPERTIES LABELS fast)
# ...and the check sees each kind of violation: a fixture tree with an upward include (flight →
# systems), a relative include out of core/, an include across the engines (lincov →
# montecarlo) and an upward link (flight → lincov). Exactly those four lines, and exit 1.
add_test(NAME layering_check_sees_violations
  COMMAND ${LINCOV_MC_LAYERING_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_layering.py
    ${CMAKE_CURRENT_SOURCE_DIR}/violations --table ${PROJECT_SOURCE_DIR}/cmake/LincovMcLayers.cmake)
set_tests_properties(layering_check_sees_violations PROPERTIES LABELS fast WILL_FAIL TRUE)
add_test(NAME layering_check_names_each_violation
  COMMAND ${LINCOV_MC_LAYERING_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_layering.py
    ${CMAKE_CURRENT_SOURCE_DIR}/violations --table ${PROJECT_SOURCE_DIR}/cmake/LincovMcLayers.cmake)
set_tests_properties(layering_check_names_each_violation PROPERTIES LABELS fast
  PASS_REGULAR_EXPRESSION
  "core/src/relative_include.cpp:2: layer 'core' includes \"../../truth/.*flight/src/upward_include.cpp:3: layer 'flight' includes <lincov_mc/systems/rendezvous_system.hpp>.*flight/CMakeLists.txt:2: layer 'flight' links lincov_mc::lincov.*lincov/include/lincov_mc/lincov/sideways.hpp:2: layer 'lincov' includes <lincov_mc/montecarlo/monte_carlo.hpp>.*4 violation")
