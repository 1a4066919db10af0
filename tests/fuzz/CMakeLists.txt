# Fuzz targets: one per parser of hostile input, each a libFuzzer entry point
# (LLVMFuzzerTestOneInput) with a seed corpus in corpus/<target>/.
#
# PRIVFLOCK_FUZZ_ENGINE
#   replay     (default) each target is linked with replay_main.cpp and ctest
#              runs it over its corpus plus seeded mutations (fuzz_replay_*,
#              a few seconds each, part of `make test`);
#   libfuzzer  clang's libFuzzer drives it (-fsanitize=fuzzer); `make fuzz`
#              configures build-fuzz so, and tests/fuzz/run-fuzzers.sh runs them.
set(PRIVFLOCK_FUZZ_ENGINE "replay" CACHE STRING "How fuzz targets are driven: replay or libfuzzer")
set_property(CACHE PRIVFLOCK_FUZZ_ENGINE PROPERTY STRINGS replay libfuzzer)
set(PRIVFLOCK_FUZZ_REPLAY_MUTATIONS 50000 CACHE STRING "Mutations per fuzz target in the replay tests")

add_custom_target(fuzz-targets)

if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  # fastddsgen's TypeObject headers say `using namespace eprosima::fastrtps::types`
  # at global scope; templates defined after that (Fast CDR's, fmt's) then see
  # ReturnCode_t's catch-all operator==, which clang's C++20 reversed operators
  # make ambiguous. The files that include those headers read the affected
  # templates first.
  target_compile_options(privflock_idl PRIVATE -include fastcdr/Cdr.h)
  set_source_files_properties(${PROJECT_SOURCE_DIR}/common/dds.cpp TARGET_DIRECTORY privflock_common
    PROPERTIES COMPILE_OPTIONS "-include;fastcdr/Cdr.h;-include;spdlog/spdlog.h")
endif()

# privflock_add_fuzz(TARGET CORPUS SOURCES... LIBS ...): fuzz_<CORPUS> from SOURCES.
function(privflock_add_fuzz corpus)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  set(name fuzz_${corpus})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS})
  add_dependencies(fuzz-targets ${name})
  if(PRIVFLOCK_FUZZ_ENGINE STREQUAL "libfuzzer")
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  elseif(PRIVFLOCK_FUZZ_ENGINE STREQUAL "replay")
    target_sources(${name} PRIVATE replay_main.cpp)
    add_test(NAME fuzz_replay_${corpus}
      COMMAND ${name} --mutations ${PRIVFLOCK_FUZZ_REPLAY_MUTATIONS} --seed 1 --max-seconds 20
              --crash-dir ${CMAKE_CURRENT_BINARY_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${corpus})
    set_tests_properties(fuzz_replay_${corpus} PROPERTIES TIMEOUT 120 LABELS fuzz)
  else()
    message(FATAL_ERROR "PRIVFLOCK_FUZZ_ENGINE must be replay or libfuzzer, got ${PRIVFLOCK_FUZZ_ENGINE}")
  endif()
endfunction()

privflock_add_fuzz(experiment SOURCES fuzz_experiment.cpp LIBS privflock_common privflock_files)
privflock_add_fuzz(npy SOURCES fuzz_npy.cpp LIBS privflock_files)
privflock_add_fuzz(tensor_file SOURCES fuzz_tensor_file.cpp LIBS privflock_files)
privflock_add_fuzz(weights_file SOURCES fuzz_weights_file.cpp LIBS privflock_adversary)
privflock_add_fuzz(checkpoint_file SOURCES fuzz_checkpoint_file.cpp LIBS privflock_files)
privflock_add_fuzz(run_checkpoint SOURCES fuzz_run_checkpoint.cpp LIBS privflock_run)
privflock_add_fuzz(flight_result SOURCES fuzz_flight_result.cpp LIBS privflock_run privflock_cluster privflock_worker)
privflock_add_fuzz(worker_status SOURCES fuzz_worker_status.cpp LIBS privflock_cluster privflock_worker)
privflock_add_fuzz(flight_task SOURCES fuzz_flight_task.cpp LIBS privflock_common privflock_worker)

# The seed corpora's generator (not run by the tests; see make_corpus.cpp).
if(PRIVFLOCK_FUZZ_ENGINE STREQUAL "replay")
  add_executable(make_fuzz_corpus make_corpus.cpp)
  target_link_libraries(make_fuzz_corpus PRIVATE privflock_run privflock_cluster privflock_worker)
endif()
