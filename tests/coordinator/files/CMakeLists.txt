# The binary codec and the file formats.
privflock_add_gtest(test_files SOURCES test_byte_io.cpp test_npy.cpp test_checkpoint_file.cpp test_tensor_file.cpp LIBS privflock_files privflock_nn)
