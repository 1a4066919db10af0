# privflock_worker: the Bullet flight simulator (robots, controllers,
# trajectories, metrics) as a library.
add_library(privflock_worker STATIC
  calibration.cpp
  trajectory.cpp
  controllers.cpp
  formation.cpp
  neighbour_grid.cpp
  metrics.cpp
  physics_world.cpp
  simulator.cpp
  trajectory_csv.cpp
)
target_include_directories(privflock_worker PUBLIC "${PROJECT_SOURCE_DIR}")
target_link_libraries(privflock_worker PUBLIC privflock_common Bullet::Bullet)

# flock-worker: the headless DDS worker process.
add_executable(flock-worker flock_worker.cpp)
target_link_libraries(flock-worker PRIVATE privflock_worker privflock_common CLI11::CLI11)
