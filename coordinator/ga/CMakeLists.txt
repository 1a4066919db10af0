# privflock_ga: the genetic algorithm (pagmo sga semantics, ask/tell).
add_library(privflock_ga STATIC
  ga.cpp
)
target_include_directories(privflock_ga PUBLIC "${PROJECT_SOURCE_DIR}")
target_link_libraries(privflock_ga PUBLIC privflock_common)
