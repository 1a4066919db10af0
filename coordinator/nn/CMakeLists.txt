# privflock_nn: the discriminator's layers (PyTorch semantics) and the networks.
add_library(privflock_nn STATIC
  batchnorm2d.cpp
  conv2d.cpp
  cross_entropy.cpp
  discriminator_net.cpp
  elementwise.cpp
  linear.cpp
  max_pool.cpp
  set_discriminator.cpp
  sgd.cpp
)
target_include_directories(privflock_nn PUBLIC "${PROJECT_SOURCE_DIR}")
target_link_libraries(privflock_nn PUBLIC privflock_common Eigen3::Eigen)
# Discriminator GEMMs: Eigen puts its packing buffers on the stack below this
# size and on the heap above it. 1 MiB covers the float network's largest
# operand (fc1, 512 × 432), so the per-batch training loop never allocates.
# PUBLIC so every translation unit instantiating Eigen sees the same value.
target_compile_definitions(privflock_nn PUBLIC EIGEN_STACK_ALLOCATION_LIMIT=1048576)
# Bit-reproducibility (see nn_types.hpp): Eigen evaluates small products
# (rows + cols + depth < 20) coefficient by coefficient, rounding packets (FMA
# chains) and the alignment-peeled scalar coefficients (sums of products)
# differently, so the result depends on the destination's address. 0 sends
# every product to the GEMM/GEMV kernels, which do not.
target_compile_definitions(privflock_nn PUBLIC EIGEN_GEMM_TO_COEFFBASED_THRESHOLD=0)
# The gather loops (im2col, max-pool) are written as masked selects over short
# runs of runtime length; GCC's -O2 cost model ("very cheap") leaves those
# scalar. Vectorising them changes no result (no reassociation: the loops hold
# no reductions).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(conv2d.cpp max_pool.cpp PROPERTIES COMPILE_OPTIONS "-fvect-cost-model=dynamic")
endif()
