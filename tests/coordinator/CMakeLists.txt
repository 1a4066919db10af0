# Tests for coordinator/, one folder per library (tests mirror files:
# coordinator/X/y.cpp is tested in tests/coordinator/X/test_y.cpp).

# GA: its operators, the algorithm, and the comparison with pagmo.
add_subdirectory(ga)

add_subdirectory(nn)
add_subdirectory(files)
add_subdirectory(adversary)
# The dispatch ledger on a fake clock (the DDS evaluator's logic without DDS).
add_subdirectory(cluster)
add_subdirectory(run)
