# privflock_run: a co-optimisation run: its phases (run_loop), the flights it
# asks for, their scores, the population book, the records, the checkpoint,
# the run directory and the progress line.
add_library(privflock_run STATIC
  flight_scoring.cpp
  flight_tasks.cpp
  population_book.cpp
  progress_display.cpp
  run_checkpoint.cpp
  run_directory.cpp
  run_loop.cpp
  run_records.cpp
  run_status.cpp
)
target_include_directories(privflock_run PUBLIC "${PROJECT_SOURCE_DIR}")
target_link_libraries(privflock_run PUBLIC privflock_adversary privflock_ga privflock_cluster privflock_files
                      privflock_worker privflock_common)
