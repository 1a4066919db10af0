# privflock_ga: the genetic algorithm (pagmo sga semantics, ask/tell) and its
# operators.
add_library(privflock_ga STATIC
  genetic_operators.cpp
  ga.cpp
)
target_include_directories(privflock_ga PUBLIC "${PROJECT_SOURCE_DIR}")
target_link_libraries(privflock_ga PUBLIC privflock_common)
