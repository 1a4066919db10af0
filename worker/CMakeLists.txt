# privflock_worker: the Bullet flight simulator (robots, controllers,
# trajectories, metrics) as a library.
add_library(privflock_worker STATIC
  trajectory.cpp
  controllers.cpp
  formation.cpp
  metrics.cpp
  physics_world.cpp
  simulator.cpp
)
target_include_directories(privflock_worker PUBLIC "${PROJECT_SOURCE_DIR}")
target_link_libraries(privflock_worker PUBLIC privflock_common Bullet::Bullet)
