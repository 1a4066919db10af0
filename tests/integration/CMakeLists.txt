# Process-level integration tests: real processes (flock-coordinator,
# flock-worker), run by ctest inside the private network namespace that
# `make test` creates.

add_test(NAME coordinator_resume
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/coordinator_resume.sh $<TARGET_FILE:flock-coordinator>
          ${PROJECT_SOURCE_DIR}/tests/data/tiny.json)
add_test(NAME coordinator_cli
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/coordinator_cli.sh $<TARGET_FILE:flock-coordinator>)
set_tests_properties(coordinator_resume coordinator_cli PROPERTIES TIMEOUT 300)

# The cluster: DdsEvaluator against real flock-worker processes. Each test uses
# its own DDS domain (101..), so ctest -j can run them side by side.
privflock_add_gtest(test_cluster SOURCES test_cluster.cpp LIBS privflock_coordinator privflock_worker)
target_compile_definitions(test_cluster PRIVATE FLOCK_WORKER_EXE="$<TARGET_FILE:flock-worker>")
add_dependencies(test_cluster flock-worker)

add_test(NAME flock_disc_cli
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/flock_disc_cli.sh $<TARGET_FILE:flock-disc> ${PROJECT_SOURCE_DIR}/tests/data/tiny.json)
set_tests_properties(flock_disc_cli PROPERTIES TIMEOUT 300)

# The whole coordinator over DDS with real workers (1/2/3 workers, spawned,
# the shipped loopback profile, a worker killed, the coordinator killed and resumed).
add_test(NAME coordinator_dds
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/coordinator_dds.sh $<TARGET_FILE:flock-coordinator> $<TARGET_FILE:flock-worker>
          ${PROJECT_SOURCE_DIR}/tests/data/tiny.json 201 ${PROJECT_SOURCE_DIR}/deploy/fastdds/loopback.xml)
set_tests_properties(coordinator_dds PROPERTIES TIMEOUT 600)
