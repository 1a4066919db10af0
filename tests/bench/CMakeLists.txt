# Benchmarks (make bench). Each is a Google Benchmark binary; none is a ctest test.

# bench_flight: flight simulation real-time factor vs a bare Bullet world.
add_executable(bench_flight bench_flight.cpp)
target_link_libraries(bench_flight PRIVATE privflock_worker benchmark::benchmark)

# bench_discriminator: one training epoch (2,400 windows) and one flight's inference.
add_executable(bench_discriminator bench_discriminator.cpp)
target_link_libraries(bench_discriminator PRIVATE privflock_coordinator benchmark::benchmark)
