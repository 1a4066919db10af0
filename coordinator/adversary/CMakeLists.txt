# privflock_adversary: observation windows, training, the weights file and the
# judge of flights (the discriminator as the run loop uses it).
add_library(privflock_adversary STATIC
  adversary.cpp
  trainer.cpp
  weights_file.cpp
  windows.cpp
)
target_include_directories(privflock_adversary PUBLIC "${PROJECT_SOURCE_DIR}")
target_link_libraries(privflock_adversary PUBLIC privflock_nn privflock_files privflock_common)
