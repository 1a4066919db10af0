# Command-line tools: flock-sim, flock-disc.

# flock-sim: one flight, locally (no DDS); prints the result as JSON.
add_executable(flock-sim flock_sim.cpp)
target_link_libraries(flock-sim PRIVATE privflock_worker CLI11::CLI11 nlohmann_json::nlohmann_json)
