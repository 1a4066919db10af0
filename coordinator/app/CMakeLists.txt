# flock-coordinator: the run loop as a process (command line, evaluator set-up,
# signal handling).
add_executable(flock-coordinator flock_coordinator.cpp)
target_link_libraries(flock-coordinator PRIVATE privflock_run privflock_cluster CLI11::CLI11)
