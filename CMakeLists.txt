cmake_minimum_required(VERSION 3.25)
project(privflock VERSION 0.1.0 LANGUAGES CXX)

# privflock: distributed private-flocking co-optimisation (see README.md).
# Every dependency comes from Debian packages installed by deploy/install-deps.sh;
# nothing is fetched at configure or build time.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

option(PRIVFLOCK_BUILD_TESTS "Build unit and integration tests" ON)
option(PRIVFLOCK_BUILD_BENCH "Build Google Benchmark programs" ON)

# Bit-for-bit determinism across workers needs the same floating-point code on
# every machine: no -ffast-math, no FMA contraction chosen per machine.
add_compile_options(-Wall -Wextra -ffp-contract=off)

# Instruction set. The default builds for any x86-64 (SSE2) and is bit-for-bit
# reproducible. -DPRIVFLOCK_ARCH=x86-64-v3 (AVX2, FMA) trains the
# discriminator about twice as fast, but Eigen's AVX kernels then round
# differently depending on where buffers happen to be aligned, so the
# discriminator (and a run's records) are no longer bit-reproducible from run
# to run. Use it for throughput experiments only.
set(PRIVFLOCK_ARCH "baseline" CACHE STRING "Instruction set: baseline or x86-64-v3 (not bit-reproducible)")
set_property(CACHE PRIVFLOCK_ARCH PROPERTY STRINGS baseline x86-64-v3)
if(PRIVFLOCK_ARCH STREQUAL "x86-64-v3")
  add_compile_options(-march=x86-64-v3)
  message(WARNING "privflock: PRIVFLOCK_ARCH=x86-64-v3: the discriminator is not bit-reproducible in this build")
elseif(NOT PRIVFLOCK_ARCH STREQUAL "baseline")
  message(FATAL_ERROR "PRIVFLOCK_ARCH must be baseline or x86-64-v3, got ${PRIVFLOCK_ARCH}")
endif()

find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(spdlog REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
include(cmake/Bullet.cmake)

if(PRIVFLOCK_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
endif()
if(PRIVFLOCK_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()

add_subdirectory(idl)
add_subdirectory(common)
add_subdirectory(worker)
add_subdirectory(coordinator)
add_subdirectory(tools)
if(PRIVFLOCK_BUILD_TESTS OR PRIVFLOCK_BUILD_BENCH)
  add_subdirectory(tests)
endif()
