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

# Instruction set: baseline (any x86-64, SSE2), x86-64-v3 (AVX2, FMA, about
# twice as fast for the discriminator), or auto (the default): x86-64-v3 when
# the compiler accepts -march=x86-64-v3 and the build host's CPU has AVX2 and
# FMA, else baseline. Pick baseline explicitly to build binaries for older
# machines.
#
# Reproducibility: every build is bit-reproducible from run to run (a run is
# a pure function of its experiment file, a resumed run continues
# byte-identically). The flight simulator is scalar IEEE code compiled with
# -ffp-contract=off, so flights are bit-identical between baseline and
# x86-64-v3 builds too. The discriminator is not: its kernels use FMA and
# wider vectors in x86-64-v3, so its weights, and hence a run's records, differ
# between a baseline and an x86-64-v3 build (each reproducible on its own).
# Keep every coordinator of one experiment on the same choice.
set(PRIVFLOCK_ARCH "auto" CACHE STRING "Instruction set: auto, baseline or x86-64-v3")
set_property(CACHE PRIVFLOCK_ARCH PROPERTY STRINGS auto baseline x86-64-v3)
set(privflock_arch "${PRIVFLOCK_ARCH}")
if(privflock_arch STREQUAL "auto")
  include(CheckCXXSourceRuns)
  set(CMAKE_REQUIRED_FLAGS "-march=x86-64-v3")
  set(CMAKE_REQUIRED_QUIET ON)
  check_cxx_source_runs([=[
    int main() {
      __builtin_cpu_init();
      return (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) ? 0 : 1;
    }]=] PRIVFLOCK_HOST_HAS_X86_64_V3)
  unset(CMAKE_REQUIRED_FLAGS)
  unset(CMAKE_REQUIRED_QUIET)
  if(PRIVFLOCK_HOST_HAS_X86_64_V3)
    set(privflock_arch "x86-64-v3")
  else()
    set(privflock_arch "baseline")
  endif()
  message(STATUS "privflock: PRIVFLOCK_ARCH=auto: building for ${privflock_arch}")
endif()
if(privflock_arch STREQUAL "x86-64-v3")
  add_compile_options(-march=x86-64-v3)
elseif(NOT privflock_arch STREQUAL "baseline")
  message(FATAL_ERROR "PRIVFLOCK_ARCH must be auto, baseline or x86-64-v3, got ${PRIVFLOCK_ARCH}")
endif()

# Sanitizers: -DPRIVFLOCK_SANITIZE=address,undefined (any -fsanitize= list the
# compiler takes) instruments every target, compile and link, with frame
# pointers for readable reports; a finding stops the program (no recovery).
# `make test-sanitize` builds build-sanitize so; `make fuzz` uses it with
# fuzzer-no-link for the libFuzzer build (tests/fuzz/CMakeLists.txt).
set(PRIVFLOCK_SANITIZE "" CACHE STRING "Comma-separated -fsanitize= list, e.g. address,undefined (empty: none)")
if(PRIVFLOCK_SANITIZE)
  add_compile_options(-fsanitize=${PRIVFLOCK_SANITIZE} -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${PRIVFLOCK_SANITIZE} -fno-sanitize-recover=all)
  message(STATUS "privflock: sanitizers ${PRIVFLOCK_SANITIZE}")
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
include(cmake/Install.cmake)
if(PRIVFLOCK_BUILD_TESTS OR PRIVFLOCK_BUILD_BENCH)
  add_subdirectory(tests)
endif()
