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
# Bit-reproducibility (see coordinator/nn_types.hpp): Eigen evaluates small
# products (rows + cols + depth < 20) coefficient by coefficient, rounding
# packets (FMA chains) and the alignment-peeled scalar coefficients (sums of
# products) differently, so the result depends on the destination's address.
# 0 sends every product to the GEMM/GEMV kernels, which do not.
target_compile_definitions(privflock_coordinator PUBLIC EIGEN_GEMM_TO_COEFFBASED_THRESHOLD=0)
# The discriminator's gather loops (im2col, max-pool) are written as masked
# selects over short runs of runtime length; GCC's -O2 cost model ("very
# cheap") leaves those scalar. Vectorising them changes no result (no
# reassociation: the loops hold no reductions).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(conv2d.cpp max_pool.cpp PROPERTIES COMPILE_OPTIONS "-fvect-cost-model=dynamic")
endif()

# flock-coordinator: the run loop as a process.
add_executable(flock-coordinator flock_coordinator.cpp)
target_link_libraries(flock-coordinator PRIVATE privflock_coordinator CLI11::CLI11)
