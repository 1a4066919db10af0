# Process-level integration tests: real processes (flock-coordinator,
# flock-worker), run by ctest inside the private network namespace that
# `make test` creates.

add_test(NAME coordinator_resume
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/coordinator_resume.sh $<TARGET_FILE:flock-coordinator>
          ${PROJECT_SOURCE_DIR}/tests/data/tiny.json)
add_test(NAME coordinator_cli
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/coordinator_cli.sh $<TARGET_FILE:flock-coordinator>)
set_tests_properties(coordinator_resume coordinator_cli PROPERTIES TIMEOUT 300)

add_test(NAME flock_disc_cli
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/flock_disc_cli.sh $<TARGET_FILE:flock-disc> ${PROJECT_SOURCE_DIR}/tests/data/tiny.json)
set_tests_properties(flock_disc_cli PROPERTIES TIMEOUT 300)
