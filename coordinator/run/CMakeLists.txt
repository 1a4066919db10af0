# privflock_run: a co-optimisation run: phases, records, checkpoints, progress.
add_library(privflock_run STATIC
  progress_display.cpp
  run_directory.cpp
  run_loop.cpp
)
target_include_directories(privflock_run PUBLIC "${PROJECT_SOURCE_DIR}")
target_link_libraries(privflock_run PUBLIC privflock_adversary privflock_ga privflock_cluster privflock_files
                      privflock_worker privflock_common)
