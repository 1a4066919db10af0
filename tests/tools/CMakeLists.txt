# Unit tests of flock-monitor's state model and rendering (no DDS).
privflock_add_gtest(test_tools SOURCES test_monitor_state.cpp test_monitor_render.cpp LIBS privflock_monitor)
