# Tests for worker/.
privflock_add_gtest(test_worker
  SOURCES test_robot_model.cpp test_controllers.cpp test_trajectory.cpp test_formation.cpp test_metrics.cpp test_simulator.cpp test_neighbours.cpp test_calibration.cpp
  LIBS privflock_worker)
