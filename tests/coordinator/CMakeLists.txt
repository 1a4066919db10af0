# Tests for coordinator/.

add_subdirectory(cluster)

# GA: operators, reinsertion, determinism, checkpoints.
privflock_add_gtest(test_ga SOURCES test_ga.cpp LIBS privflock_ga)

# GA versus pagmo's sga (distributions). pagmo is a test-only dependency; its
# CMake config pulls in Boost (serialization), Eigen3 and Threads itself.
find_package(Pagmo CONFIG QUIET)
if(Pagmo_FOUND)
  privflock_add_gtest(test_ga_pagmo SOURCES test_ga_pagmo.cpp LIBS privflock_ga Pagmo::pagmo)
else()
  message(STATUS "pagmo not found: test_ga_pagmo is registered as a skipped test")
  privflock_add_gtest(test_ga_pagmo SOURCES test_ga_pagmo_skip.cpp LIBS)
endif()

# The run loop in-process (short runs on tests/data/tiny.json).
privflock_add_gtest(test_run_loop SOURCES test_run_loop.cpp LIBS privflock_run)

# Discriminator: layers, network, trainer, files, and the PyTorch comparison.
privflock_add_gtest(test_discriminator
  SOURCES
    test_nn_layers.cpp
    test_discriminator_net.cpp
    test_discriminator_alloc.cpp
    test_discriminator_files.cpp
    test_discriminator_torch.cpp
  LIBS privflock_adversary)

# Discriminator results do not depend on buffer addresses (global operator new
# shifted off 64-byte boundaries; its own binary because of the replacement).
privflock_add_gtest(test_nn_alignment SOURCES test_nn_alignment.cpp LIBS privflock_adversary)
