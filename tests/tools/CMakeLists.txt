# Unit tests of flock-monitor's state model and rendering (no DDS).
privflock_add_gtest(test_tools SOURCES test_monitor_state.cpp test_monitor_render.cpp LIBS privflock_monitor)

# The folders' include rules (docs/design.md "Folders and include rules"),
# and a self-test showing the checker catches a broken rule.
add_test(NAME include_rules COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/include_rules.py ${PROJECT_SOURCE_DIR})
add_test(NAME include_rules_self_test COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/include_rules.py --self-test)

# flock-plot on a tiny real run (made once by the test with flock-coordinator,
# which publishes progress over DDS: run inside the private namespace, as
# `make test` runs ctest): every figure drawn, its CSV equal to the run's
# records, damaged and missing files exit 2 naming the file, --follow.
add_test(NAME flock_plot
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_flock_plot.py $<TARGET_FILE:flock-coordinator>
          ${PROJECT_SOURCE_DIR}/tests/data/tiny.json)
set_tests_properties(flock_plot PROPERTIES TIMEOUT 240)

# flock-eval's library: statistics, the observer (noise, shuffled order), the
# verdicts and retrained adversary, the champions report and the matrix.
privflock_add_gtest(test_eval
  SOURCES test_eval_stats.cpp test_eval_observer.cpp test_eval_verdicts.cpp test_eval_champions.cpp
  LIBS privflock_eval)

# flock-eval end to end: reports independent of the thread count, Markdown,
# and bad input (exit 2 naming the problem).
add_test(NAME flock_eval_cli
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/flock_eval_cli.sh $<TARGET_FILE:flock-eval> $<TARGET_FILE:flock-disc>)
set_tests_properties(flock_eval_cli PROPERTIES TIMEOUT 300)

# The reproduction report's verdict rules on hand-made numbers (no binaries).
add_test(NAME reproduce_rules COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_reproduce_rules.py)

# flock-report and flock-plot's SM2/SM3 figures on a tiny reproduction folder
# made by the test (one tiny flock-coordinator run, over DDS: inside the
# private namespace, as `make test` runs ctest; real flock-eval reports):
# REPORT.md regenerated identically, verdicts by the rules, missing and
# damaged inputs exit 2 naming the file, figure CSVs equal to the JSON.
add_test(NAME flock_report
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_flock_report.py $<TARGET_FILE:flock-coordinator>
          $<TARGET_FILE:flock-eval> ${PROJECT_SOURCE_DIR}/tests/data/tiny.json)
set_tests_properties(flock_report PROPERTIES TIMEOUT 240)
