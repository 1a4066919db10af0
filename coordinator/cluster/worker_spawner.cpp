#include "coordinator/cluster/worker_spawner.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <thread>

#include <spdlog/spdlog.h>

extern char** environ;

namespace privflock {

namespace fs = std::filesystem;

std::string find_worker_executable() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    for (const fs::path& candidate : {self.parent_path() / "flock-worker",
                                      self.parent_path().parent_path() / "worker" / "flock-worker"}) {
      if (fs::exists(candidate, ec)) return candidate.string();
    }
  }
  return "flock-worker";
}

WorkerSpawner::WorkerSpawner(const SpawnSettings& s) {
  if (!s.log_dir.empty()) fs::create_directories(s.log_dir);
  for (int i = 1; i <= s.count; ++i) {
    const std::string name = s.name_prefix + "-" + std::to_string(i);
    std::vector<std::string> args{s.executable,         "--slots",  std::to_string(s.slots),
                                  "--domain",           std::to_string(s.domain), "--name", name,
                                  "--lease",            std::to_string(s.lease_s)};
    if (!s.profile.empty()) {
      args.push_back("--profile");
      args.push_back(s.profile);
    }
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);

    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    const std::string log = s.log_dir.empty() ? "/dev/null" : s.log_dir + "/" + name + ".log";
    posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
    posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
    // The coordinator blocks SIGINT/SIGTERM for its signal thread; a worker must
    // start with them unblocked and default, and in its own process group so a
    // terminal's Ctrl-C reaches only the coordinator, which stops it in order.
    posix_spawnattr_t attr;
    posix_spawnattr_init(&attr);
    sigset_t none, defaults;
    sigemptyset(&none);
    sigemptyset(&defaults);
    sigaddset(&defaults, SIGINT);
    sigaddset(&defaults, SIGTERM);
    sigaddset(&defaults, SIGPIPE);
    posix_spawnattr_setsigmask(&attr, &none);
    posix_spawnattr_setsigdefault(&attr, &defaults);
    posix_spawnattr_setpgroup(&attr, 0);
    posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF | POSIX_SPAWN_SETPGROUP);
    pid_t pid = 0;
    const int rc = posix_spawnp(&pid, s.executable.c_str(), &actions, &attr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    posix_spawnattr_destroy(&attr);
    if (rc != 0) {
      stop_all();
      throw std::runtime_error("cannot start worker " + s.executable + ": " + std::strerror(rc));
    }
    pids_.push_back(pid);
    spdlog::info("started local worker {} (pid {}, {} slot{}, log {})", name, pid, s.slots, s.slots == 1 ? "" : "s",
                 log);
  }
}

WorkerSpawner::~WorkerSpawner() { stop_all(); }

void WorkerSpawner::stop_all() {
  for (pid_t pid : pids_) ::kill(pid, SIGTERM);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  for (pid_t pid : pids_) {
    for (;;) {
      int status = 0;
      const pid_t r = ::waitpid(pid, &status, WNOHANG);
      if (r == pid || (r < 0 && errno != EINTR)) break;
      if (std::chrono::steady_clock::now() > deadline) {
        spdlog::warn("local worker pid {} did not stop on SIGTERM; killing it", pid);
        ::kill(pid, SIGKILL);
        ::waitpid(pid, &status, 0);
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  pids_.clear();
}

}  // namespace privflock
