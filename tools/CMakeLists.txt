# Command-line tools: flock-sim, flock-disc.

# flock-sim: one flight, locally (no DDS); prints the result as JSON.
add_executable(flock-sim flock_sim.cpp)
target_link_libraries(flock-sim PRIVATE privflock_worker CLI11::CLI11 nlohmann_json::nlohmann_json)

# flock-disc: discriminator weights (info, init), inference (predict),
# training (train) and data collection from simulated flights (collect).
add_executable(flock-disc flock_disc.cpp)
target_link_libraries(flock-disc PRIVATE privflock_coordinator privflock_worker CLI11::CLI11 nlohmann_json::nlohmann_json)
