# The run in-process: the loop, its checkpoint, its records (short runs on tests/data/tiny.json).
privflock_add_gtest(test_run SOURCES test_run_loop.cpp test_run_checkpoint.cpp test_run_records.cpp LIBS privflock_run)
