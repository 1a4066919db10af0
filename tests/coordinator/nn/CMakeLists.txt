# The layers (gradients by finite differences in the double build) and the networks.
privflock_add_gtest(test_nn
  SOURCES
    test_batchnorm2d.cpp
    test_conv2d.cpp
    test_cross_entropy.cpp
    test_discriminator_net.cpp
    test_elementwise.cpp
    test_linear.cpp
    test_max_pool.cpp
    test_set_discriminator.cpp
  LIBS privflock_adversary)

# Results do not depend on buffer addresses (global operator new shifted off
# 64-byte boundaries; its own binary because of the replacement).
privflock_add_gtest(test_nn_alignment SOURCES test_nn_alignment.cpp LIBS privflock_adversary)
