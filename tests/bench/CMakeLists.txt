# Benchmarks (make bench). Each is a Google Benchmark binary; none is a ctest test.

# bench_flight: flight simulation real-time factor vs a bare Bullet world.
add_executable(bench_flight bench_flight.cpp)
target_link_libraries(bench_flight PRIVATE privflock_worker benchmark::benchmark)

# bench_discriminator: one training epoch (2,400 windows) and one flight's inference.
add_executable(bench_discriminator bench_discriminator.cpp)
target_link_libraries(bench_discriminator PRIVATE privflock_adversary benchmark::benchmark)

# bench_dds: the DDS cluster (flights/s vs local, dispatch round trip, result ingest).
add_executable(bench_dds bench_dds.cpp)
target_link_libraries(bench_dds PRIVATE privflock_cluster privflock_worker benchmark::benchmark)
target_compile_definitions(bench_dds PRIVATE FLOCK_WORKER_EXE="$<TARGET_FILE:flock-worker>"
                                            PRIVFLOCK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(bench_dds flock-worker)
