privflock_add_gtest(test_common
  SOURCES test_config.cpp test_chromosome.cpp test_objective.cpp test_rng.cpp test_det_math.cpp test_wire.cpp test_atomic_file.cpp test_task_filter.cpp test_json_codec.cpp test_gettid_cache.cpp
  LIBS privflock_common)
