# privflock_cluster: where flights run. The evaluator seam, the in-process
# evaluator, the DDS evaluator over a worker pool with its dispatch ledger (the
# pool's bookkeeping, no Fast DDS), the local worker spawner and the
# run-progress publisher.
add_library(privflock_cluster STATIC
  dds_evaluator.cpp
  dispatch_ledger.cpp
  local_evaluator.cpp
  progress_publisher.cpp
  worker_spawner.cpp
)
target_include_directories(privflock_cluster PUBLIC "${PROJECT_SOURCE_DIR}")
target_link_libraries(privflock_cluster PUBLIC privflock_common privflock_worker)
