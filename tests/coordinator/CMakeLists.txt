# Tests for coordinator/.

# GA: its operators, the algorithm, and the comparison with pagmo.
add_subdirectory(ga)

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
