# Unit tests of flock-monitor's state model and rendering (no DDS).
privflock_add_gtest(test_tools SOURCES test_monitor_state.cpp test_monitor_render.cpp LIBS privflock_monitor)

# The folders' include rules (docs/design.md "Folders and include rules"),
# and a self-test showing the checker catches a broken rule.
add_test(NAME include_rules COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/include_rules.py ${PROJECT_SOURCE_DIR})
add_test(NAME include_rules_self_test COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/include_rules.py --self-test)
