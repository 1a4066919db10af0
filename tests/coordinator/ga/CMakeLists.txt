# Tests for coordinator/ga/.

# GA: operators, reinsertion, determinism, checkpoints.
privflock_add_gtest(test_ga SOURCES test_ga.cpp test_genetic_operators.cpp LIBS privflock_ga)

# GA versus pagmo's sga (distributions). pagmo is a test-only dependency; its
# CMake config pulls in Boost (serialization), Eigen3 and Threads itself.
find_package(Pagmo CONFIG QUIET)
if(Pagmo_FOUND)
  privflock_add_gtest(test_ga_pagmo SOURCES test_ga_pagmo.cpp LIBS privflock_ga Pagmo::pagmo)
else()
  message(STATUS "pagmo not found: test_ga_pagmo is registered as a skipped test")
  privflock_add_gtest(test_ga_pagmo SOURCES test_ga_pagmo_skip.cpp LIBS)
endif()
