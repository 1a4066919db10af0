# Command-line tools: flock-sim, flock-disc.

# flock-sim: one flight, locally (no DDS); prints the result as JSON.
add_executable(flock-sim flock_sim.cpp)
target_link_libraries(flock-sim PRIVATE privflock_worker CLI11::CLI11 nlohmann_json::nlohmann_json)

# flock-disc: discriminator weights (info, init), inference (predict),
# training (train) and data collection from simulated flights (collect).
add_executable(flock-disc flock_disc.cpp)
target_link_libraries(flock-disc PRIVATE privflock_adversary privflock_cluster privflock_worker CLI11::CLI11 nlohmann_json::nlohmann_json)

# flock-monitor: live dashboard / JSON snapshot / event log of the runs and
# workers on a DDS domain. The state model and rendering are a library so the
# unit tests (tests/tools) can use them without DDS.
add_library(privflock_monitor STATIC monitor_state.cpp monitor_render.cpp)
target_include_directories(privflock_monitor PUBLIC "${PROJECT_SOURCE_DIR}")
target_link_libraries(privflock_monitor PUBLIC privflock_common nlohmann_json::nlohmann_json)
add_executable(flock-monitor flock_monitor.cpp monitor_dds.cpp monitor_terminal.cpp)
target_link_libraries(flock-monitor PRIVATE privflock_monitor privflock_common CLI11::CLI11 nlohmann_json::nlohmann_json)

# flock-eval: re-fly a run's champions on fresh seeds and judge them with the
# run's discriminators and a retrained adversary; the generalisation matrix.
# The evaluation is a library so the unit tests (tests/tools) can use it.
add_library(privflock_eval STATIC
  eval/champions.cpp
  eval/controller_flights.cpp
  eval/eval_options.cpp
  eval/matrix.cpp
  eval/observed_flights.cpp
  eval/observer.cpp
  eval/parallel.cpp
  eval/report_text.cpp
  eval/run_source.cpp
  eval/stats.cpp
  eval/verdicts.cpp
)
target_include_directories(privflock_eval PUBLIC "${PROJECT_SOURCE_DIR}")
target_link_libraries(privflock_eval PUBLIC privflock_adversary privflock_cluster privflock_worker privflock_common
                      nlohmann_json::nlohmann_json)
add_executable(flock-eval flock_eval.cpp)
target_link_libraries(flock-eval PRIVATE privflock_eval CLI11::CLI11 nlohmann_json::nlohmann_json)
