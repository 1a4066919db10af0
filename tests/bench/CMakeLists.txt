# Benchmarks (make bench). Each is a Google Benchmark binary; none is a ctest test.
