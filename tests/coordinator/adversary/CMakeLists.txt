# Windows, observation orders, the training set, the weights file, training and the PyTorch comparison.
privflock_add_gtest(test_adversary
  SOURCES
    test_discriminator_torch.cpp
    test_observation_order.cpp
    test_trainer.cpp
    test_trainer_alloc.cpp
    test_weights_file.cpp
    test_windows.cpp
  LIBS privflock_adversary)
