// Which build a binary is: the project version, the git commit it was built
// from, the instruction set (PRIVFLOCK_ARCH) and the compiler. Every binary
// prints it for --version (common/cli.hpp), and flock-worker advertises
// build_id() in its WorkerStatus so flock-monitor shows which build each
// worker runs (a run is bit-reproducible only on one build: docs/design.md
// "Determinism").
//
// The commit comes from a header generated at every build
// (cmake/GitCommit.cmake) and rewritten only when it changes; only
// build_info.cpp includes it, so a new commit recompiles one file.
#pragma once

#include <cstdint>
#include <string>

namespace privflock {

struct BuildInfo {
  std::string version;     // the project's VERSION in CMakeLists.txt, e.g. "0.1.0"
  std::string commit;      // full git hash, "-dirty" appended for a modified tree, or "unknown"
  std::string arch;        // the instruction set built for: "baseline" or "x86-64-v3"
  std::string arch_option; // PRIVFLOCK_ARCH as configured: "auto", "baseline" or "x86-64-v3"
  std::string compiler;    // e.g. "gcc 12.2.0"
  std::string build_type;  // CMAKE_BUILD_TYPE, e.g. "Release"
};

const BuildInfo& build_info();

// One token naming the build, for WorkerStatus.build_id and the monitor:
// VERSION+COMMIT12[-dirty]/ARCH/COMPILER, e.g. "0.1.0+57f6ecf9a1b2/x86-64-v3/gcc-12.2.0"
// ("unknown" for the commit outside git). Two binaries with the same id fly
// and train identically.
std::string build_id();

// A calibration digest (WorkerStatus / RunProgress.calibration_digest,
// worker/calibration.hpp) as 16 lower-case hex digits, as logs and monitors show it.
std::string digest_hex(std::uint64_t digest);

// What --version prints: "PROGRAM VERSION" then one "key: value" line each
// for commit, arch, compiler, build type and build id.
std::string version_text(const std::string& program);

}  // namespace privflock
