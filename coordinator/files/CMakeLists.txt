# privflock_files: the coordinator's file formats (tensors, checkpoints, .npy).
add_library(privflock_files STATIC
  byte_io.cpp
  checkpoint_file.cpp
  npy.cpp
  tensor_file.cpp
)
target_include_directories(privflock_files PUBLIC "${PROJECT_SOURCE_DIR}")
target_link_libraries(privflock_files PUBLIC privflock_common)
