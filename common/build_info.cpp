#include "common/build_info.hpp"

#include <cstdio>

#include <privflock_build/git_commit.hpp>

#ifndef PRIVFLOCK_VERSION
#error "PRIVFLOCK_VERSION must be defined by the build (common/CMakeLists.txt)"
#endif

namespace privflock {

namespace {

std::string compiler_name() {
#if defined(__clang__)
  return std::string("clang ") + __clang_version__;
#elif defined(__GNUC__)
  return std::string("gcc ") + __VERSION__;
#else
  return "unknown compiler";
#endif
}

}  // namespace

const BuildInfo& build_info() {
  static const BuildInfo info{PRIVFLOCK_VERSION,   PRIVFLOCK_GIT_COMMIT, PRIVFLOCK_ARCH_BUILT,
                              PRIVFLOCK_ARCH_OPTION, compiler_name(),    PRIVFLOCK_BUILD_TYPE};
  return info;
}

std::string build_id() {
  const BuildInfo& b = build_info();
  std::string commit = b.commit;
  if (commit != "unknown") {
    const bool dirty = commit.size() > 6 && commit.ends_with("-dirty");
    commit = commit.substr(0, 12) + (dirty ? "-dirty" : "");
  }
  std::string compiler = b.compiler;
  for (char& c : compiler)
    if (c == ' ') c = '-';
  return b.version + "+" + commit + "/" + b.arch + "/" + compiler;
}

std::string digest_hex(std::uint64_t digest) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(digest));
  return buf;
}

std::string version_text(const std::string& program) {
  const BuildInfo& b = build_info();
  return program + " " + b.version + "\n" +
         "commit: " + b.commit + "\n" +
         "arch: " + b.arch + " (PRIVFLOCK_ARCH=" + b.arch_option + ")\n" +
         "compiler: " + b.compiler + "\n" +
         "build type: " + b.build_type + "\n" +
         "build id: " + build_id();
}

}  // namespace privflock
