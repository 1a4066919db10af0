# Tests mirror the source folders. Each folder's tests are one GoogleTest
# binary registered with ctest (gtest_discover_tests).
include(GoogleTest)

# privflock_add_gtest(NAME SOURCES... LIBS ...)
function(privflock_add_gtest name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    PRIVFLOCK_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    PRIVFLOCK_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

if(PRIVFLOCK_BUILD_TESTS)
  add_subdirectory(common)
  add_subdirectory(worker)
  add_subdirectory(coordinator)
  add_subdirectory(integration)
  add_subdirectory(interop)
  add_subdirectory(tools)
  add_subdirectory(fuzz)
endif()
if(PRIVFLOCK_BUILD_BENCH)
  add_subdirectory(bench)
endif()
