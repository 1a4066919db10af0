# Process-level integration tests: real processes (flock-coordinator,
# flock-worker), run by ctest inside the private network namespace that
# `make test` creates.

add_test(NAME coordinator_resume
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/coordinator_resume.sh $<TARGET_FILE:flock-coordinator>
          ${PROJECT_SOURCE_DIR}/tests/data/tiny.json)
# The same with the set network as adversary and shuffled observation order.
add_test(NAME coordinator_resume_set
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/coordinator_resume.sh $<TARGET_FILE:flock-coordinator>
          ${PROJECT_SOURCE_DIR}/tests/data/tiny_set.json)
add_test(NAME coordinator_cli
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/coordinator_cli.sh $<TARGET_FILE:flock-coordinator>)
set_tests_properties(coordinator_resume coordinator_resume_set coordinator_cli PROPERTIES TIMEOUT 300)

# The cluster: DdsEvaluator against real flock-worker processes. Each test uses
# its own DDS domain (101..), so ctest -j can run them side by side.
privflock_add_gtest(test_cluster SOURCES test_cluster.cpp LIBS privflock_cluster privflock_worker)
target_compile_definitions(test_cluster PRIVATE FLOCK_WORKER_EXE="$<TARGET_FILE:flock-worker>")
add_dependencies(test_cluster flock-worker)

add_test(NAME flock_disc_cli
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/flock_disc_cli.sh $<TARGET_FILE:flock-disc> ${PROJECT_SOURCE_DIR}/tests/data/tiny.json)
set_tests_properties(flock_disc_cli PROPERTIES TIMEOUT 300)

# flock-monitor against a fake publisher (flock-test-publisher), real
# flock-worker processes, a tmux pane and (once it can spawn workers) a real
# flock-coordinator run. One ctest per case, each on its own DDS domain
# (150..169); a case whose prerequisites are missing exits 77 (skipped).
add_executable(flock-test-publisher monitor_publisher.cpp)
target_link_libraries(flock-test-publisher PRIVATE privflock_common CLI11::CLI11)
foreach(case late_joiner killed_worker two_runs nothing_seen follow_events dashboard_tmux real_run)
  add_test(NAME monitor_${case}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/monitor_cli.sh ${case} $<TARGET_FILE:flock-monitor>
            $<TARGET_FILE:flock-test-publisher> $<TARGET_FILE:flock-worker> $<TARGET_FILE:flock-coordinator>
            ${PROJECT_SOURCE_DIR}/tests/data/tiny.json)
  set_tests_properties(monitor_${case} PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE 77)
endforeach()

# The whole coordinator over DDS with real workers (1/2/3 workers, spawned,
# the shipped loopback profile, a worker killed, the coordinator killed and resumed).
add_test(NAME coordinator_dds
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/coordinator_dds.sh $<TARGET_FILE:flock-coordinator> $<TARGET_FILE:flock-worker>
          ${PROJECT_SOURCE_DIR}/tests/data/tiny.json 201 ${PROJECT_SOURCE_DIR}/deploy/fastdds/loopback.xml)
set_tests_properties(coordinator_dds PROPERTIES TIMEOUT 600)

# A mixed pool (issue 16): a worker with a perturbed calibration digest is
# refused (coordinator log, flock-monitor JSON / dashboard / --follow), flies
# nothing, and the run is byte-identical to the in-process one; the digest is
# the same with glibc's FMA code paths off. Domain 202.
add_test(NAME mixed_pool
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mixed_pool.sh $<TARGET_FILE:flock-coordinator> $<TARGET_FILE:flock-worker>
          $<TARGET_FILE:flock-monitor> ${PROJECT_SOURCE_DIR}/tests/data/tiny.json 202)
set_tests_properties(mixed_pool PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77)

# Across hosts: a coordinator host, two worker hosts and a discovery-server
# host built from private namespaces on a private bridge (nshosts.sh); LAN
# multicast (also N = 50 robots), a cut link, a Discovery Server, DDS Security
# over LAN multicast and over unicast peers with multicast off; workers
# started by deploy/launch-workers.sh. Domains 221-223, only inside its own
# namespaces. Skipped (77) where namespaces cannot be made.
add_test(NAME multihost
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/multihost.sh $<TARGET_FILE:flock-coordinator> $<TARGET_FILE:flock-worker>
          $<TARGET_FILE:flock-monitor> ${PROJECT_SOURCE_DIR}/tests/data/tiny.json 221 ${PROJECT_SOURCE_DIR})
# RUN_SERIAL: it starts many processes and is timing-sensitive; alone it is far less loaded.
# Labelled "multihost": `make test-multihost` runs only this test.
set_tests_properties(multihost PROPERTIES TIMEOUT 420 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE LABELS multihost)

# Hostile input (issue 17): damaged logs, refused resumes, unsafe names,
# special files as outputs, a worker that cannot start, command-line errors.
add_test(NAME hostile_input
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/hostile_input.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}/tests/data/tiny.json)
set_tests_properties(hostile_input PROPERTIES TIMEOUT 300)

# --version of every binary names the version, the source tree's commit, the
# arch and the compiler; cmake/GitCommit.cmake alone ("unknown", "-dirty").
add_test(NAME version_cli
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/version_cli.sh ${PROJECT_SOURCE_DIR} ${PROJECT_VERSION}
          $<TARGET_FILE:flock-coordinator> $<TARGET_FILE:flock-worker> $<TARGET_FILE:flock-monitor>
          $<TARGET_FILE:flock-sim> $<TARGET_FILE:flock-disc> $<TARGET_FILE:flock-eval>)
set_tests_properties(version_cli PROPERTIES TIMEOUT 60)

# The Debian package: built once by CPack into build/tests/package (fixture
# privflock_deb), then its control fields, contents, conffiles, maintainer
# scripts, lintian, a run with the installed binaries against the build
# tree's (DDS domain 229), and cmake --install to /opt/privflock via DESTDIR.
add_test(NAME package_build
  COMMAND ${CMAKE_COMMAND} -E env --unset=DESTDIR
          ${CMAKE_CPACK_COMMAND} --config ${PROJECT_BINARY_DIR}/CPackConfig.cmake -B ${PROJECT_BINARY_DIR}/tests/package)
set_tests_properties(package_build PROPERTIES TIMEOUT 300 FIXTURES_SETUP privflock_deb RESOURCE_LOCK privflock_deb_dir)
set(PRIVFLOCK_TEST_DEB ${PROJECT_BINARY_DIR}/tests/package/privflock_${PROJECT_VERSION}_amd64.deb)
add_test(NAME package_deb
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/package_deb.sh ${PRIVFLOCK_TEST_DEB} ${PROJECT_BINARY_DIR} ${PROJECT_VERSION}
          ${PROJECT_SOURCE_DIR}/tests/data/tiny.json 229)
set_tests_properties(package_deb PROPERTIES TIMEOUT 400 FIXTURES_REQUIRED privflock_deb)

# deploy/launch-workers.sh --deploy / --status / --stop on fake hosts (a
# folder each as its root; ssh and scp replaced through FLOCK_SSH / FLOCK_SCP),
# the workers real installed flock-worker processes on DDS domain 230, seen
# by flock-monitor with the package's build id.
add_test(NAME launch_workers_deploy
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/launch_workers_deploy.sh ${PROJECT_SOURCE_DIR} ${PRIVFLOCK_TEST_DEB} 230)
set_tests_properties(launch_workers_deploy PROPERTIES TIMEOUT 300 FIXTURES_REQUIRED privflock_deb)

# Scale (issue 16): 64 single-slot flock-worker processes spawned by the
# coordinator, on the built-in loopback transports (DDS domain 210), as a
# standing pool started before the coordinator (212) and through a Discovery
# Server on 127.0.0.1 (domain 211): every worker ready,
# every worker flies, outputs byte-identical to in-process. Labelled "scale":
# `ctest -L scale` runs only this test. RUN_SERIAL: 64 processes on the machine.
add_test(NAME scale64
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/scale64.sh $<TARGET_FILE:flock-coordinator> $<TARGET_FILE:flock-worker>
          ${PROJECT_SOURCE_DIR}/tests/data/scale64.json 210 ${PROJECT_SOURCE_DIR}/deploy/fastdds/discovery-client.xml
          ${PROJECT_SOURCE_DIR}/deploy/fastdds/discovery-server.xml 64)
set_tests_properties(scale64 PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE LABELS scale)

# DDS Security (issue 14): a PKI made by deploy/security/make-pki.sh inside the
# test; a secure run byte-identical to the plain one; an unauthenticated
# intruder (flock-security-probe) that sees nothing and reaches no one; worker
# and monitor certificates that cannot publish what their role may not; bad
# files (expired, another identity CA, permissions signed by the identity CA)
# refused with exit 2 naming the file. Domain 214.
add_executable(flock-security-probe security_probe.cpp)
target_link_libraries(flock-security-probe PRIVATE privflock_common CLI11::CLI11)
add_test(NAME security
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/security.sh $<TARGET_FILE:flock-coordinator> $<TARGET_FILE:flock-worker>
          $<TARGET_FILE:flock-monitor> $<TARGET_FILE:flock-security-probe> ${PROJECT_SOURCE_DIR}/tests/data/tiny.json
          214 ${PROJECT_SOURCE_DIR})
set_tests_properties(security PROPERTIES TIMEOUT 600)
