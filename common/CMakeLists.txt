# privflock_common: experiment config, chromosome, flight spec/result, objective,
# repeatable RNG, conversions to and from the DDS types. Used by every process.
add_library(privflock_common STATIC
  config.cpp
  json_codec.cpp
  chromosome.cpp
  objective.cpp
  wire.cpp
  atomic_file.cpp
  dds.cpp
  task_filter.cpp
)
target_include_directories(privflock_common PUBLIC "${PROJECT_SOURCE_DIR}")
target_link_libraries(privflock_common PUBLIC privflock_idl fastrtps nlohmann_json::nlohmann_json spdlog::spdlog)
