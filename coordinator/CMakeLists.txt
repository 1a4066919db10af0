# privflock_coordinator: discriminator (CNN, trainer), GA, evaluators, run loop.
add_library(privflock_coordinator STATIC
  ga.cpp
)
target_link_libraries(privflock_coordinator PUBLIC privflock_common)
