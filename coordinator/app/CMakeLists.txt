# privflock_app: flock-coordinator's command line, where its flights run
# (evaluator, spawned workers, progress publisher), its run id and signal
# handling; flock-coordinator is main() over it.
add_library(privflock_app STATIC
  coordinator_options.cpp
  flight_pool.cpp
  run_identity.cpp
  run_start.cpp
  signal_stopper.cpp
)
target_include_directories(privflock_app PUBLIC "${PROJECT_SOURCE_DIR}")
target_link_libraries(privflock_app PUBLIC privflock_run privflock_cluster CLI11::CLI11 Threads::Threads)

add_executable(flock-coordinator flock_coordinator.cpp)
target_link_libraries(flock-coordinator PRIVATE privflock_app)
# Where the README and scripts look for it: build/coordinator/flock-coordinator.
set_target_properties(flock-coordinator PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/coordinator")
