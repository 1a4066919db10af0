# privflock_worker: the Bullet flight simulator (robots, controllers,
# trajectories, metrics) as a library.
