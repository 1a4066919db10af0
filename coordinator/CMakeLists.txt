# privflock_coordinator: discriminator (CNN, trainer), GA, evaluators, run loop.
add_library(privflock_coordinator STATIC
  adversary.cpp
  batchnorm2d.cpp
  checkpoint_file.cpp
  conv2d.cpp
  cross_entropy.cpp
  dds_evaluator.cpp
  discriminator_net.cpp
  elementwise.cpp
  ga.cpp
  linear.cpp
  local_evaluator.cpp
  max_pool.cpp
  npy.cpp
  progress_publisher.cpp
  progress_display.cpp
  run_directory.cpp
  run_loop.cpp
  sgd.cpp
  tensor_file.cpp
  trainer.cpp
  weights_file.cpp
  windows.cpp
  worker_spawner.cpp
)
target_include_directories(privflock_coordinator PUBLIC "${PROJECT_SOURCE_DIR}")
target_link_libraries(privflock_coordinator PUBLIC privflock_common privflock_worker Eigen3::Eigen)
# Discriminator GEMMs: Eigen puts its packing buffers on the stack below this
# size and on the heap above it. 1 MiB covers the float network's largest
# operand (fc1, 512 × 432), so the per-batch training loop never allocates.
# PUBLIC so every translation unit instantiating Eigen sees the same value.
target_compile_definitions(privflock_coordinator PUBLIC EIGEN_STACK_ALLOCATION_LIMIT=1048576)

# flock-coordinator: the run loop as a process.
add_executable(flock-coordinator flock_coordinator.cpp)
target_link_libraries(flock-coordinator PRIVATE privflock_coordinator CLI11::CLI11)
