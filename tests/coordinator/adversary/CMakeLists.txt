# Windows, observation orders, the training set, the weights file, training and the PyTorch comparison.
privflock_add_gtest(test_adversary
  SOURCES
    test_discriminator_torch.cpp
    test_observation_order.cpp
    test_trainer.cpp
    test_weights_file.cpp
    test_windows.cpp
  LIBS privflock_adversary)

# The training loop's allocation count: its own binary because it interposes
# malloc. Under ASan (which owns malloc and calls it before it is ready) the
# interposer is left out and the test says it skipped.
privflock_add_gtest(test_trainer_alloc SOURCES test_trainer_alloc.cpp LIBS privflock_adversary)
if(PRIVFLOCK_SANITIZE)
  target_compile_definitions(test_trainer_alloc PRIVATE PRIVFLOCK_NO_MALLOC_INTERPOSER)
endif()
