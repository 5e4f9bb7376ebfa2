# Every shipped scenario's lincov.json and montecarlo.json statistics against recorded digests
# (tests/golden/statistics_digest.py): a refactoring that should not move a number must leave
# them bit-identical. Recorded with `statistics_digest.py build/app/lincov-mc . --record`.
find_program(LINCOV_MC_GOLDEN_PYTHON NAMES python3 HINTS /usr/bin REQUIRED)
add_test(NAME golden_statistics
  COMMAND ${LINCOV_MC_GOLDEN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/statistics_digest.py
          $<TARGET_FILE:lincov-mc> ${PROJECT_SOURCE_DIR} --check)
set_tests_properties(golden_statistics PROPERTIES LABELS slow SKIP_RETURN_CODE 77 TIMEOUT 600)
