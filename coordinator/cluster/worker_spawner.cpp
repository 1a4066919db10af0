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

namespace {

std::string exit_description(int status) {
  if (WIFEXITED(status)) return "exited with status " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return std::string("was killed by signal ") + std::to_string(WTERMSIG(status));
  return "stopped";
}

}  // namespace

WorkerSpawner::WorkerSpawner(const SpawnSettings& s, AllDead on_all_dead)
    : settings_(s), on_all_dead_(std::move(on_all_dead)) {
  if (!s.log_dir.empty()) fs::create_directories(s.log_dir);
  for (int i = 1; i <= s.count; ++i) {
    Child c;
    c.name = s.name_prefix + "-" + std::to_string(i);
    c.log = s.log_dir.empty() ? "/dev/null" : s.log_dir + "/" + c.name + ".log";
    try {
      c.pid = spawn(c);
    } catch (...) {
      stop_all();
      throw;
    }
    spdlog::info("started local worker {} (pid {}, {} slot{}, log {})", c.name, c.pid, s.slots,
                 s.slots == 1 ? "" : "s", c.log);
    children_.push_back(std::move(c));
  }
  watcher_ = std::thread([this] { watch(); });
}

pid_t WorkerSpawner::spawn(const Child& c) const {
  const SpawnSettings& s = settings_;
  std::vector<std::string> args{s.executable, "--slots", std::to_string(s.slots), "--domain", std::to_string(s.domain),
                                "--name",     c.name,    "--lease",             std::to_string(s.lease_s)};
  if (!s.profile.empty()) {
    args.push_back("--profile");
    args.push_back(s.profile);
  }
  if (!s.security.empty()) {
    args.push_back("--security");
    args.push_back(s.security);
  }
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, c.log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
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
  if (rc != 0) throw std::runtime_error("cannot start worker " + s.executable + ": " + std::strerror(rc));
  return pid;
}

void WorkerSpawner::watch() {
  std::unique_lock lock(mutex_);
  while (!stopping_) {
    reap_locked();
    cv_.wait_for(lock, std::chrono::milliseconds(200));
  }
}

void WorkerSpawner::reap_locked() {
  bool any_running = false;
  for (Child& c : children_) {
    if (c.pid > 0) {
      int status = 0;
      if (::waitpid(c.pid, &status, WNOHANG) != c.pid) {
        any_running = true;
        continue;
      }
      spdlog::error("local worker {} (pid {}) {}; its log: {}", c.name, c.pid, exit_description(status), c.log);
      c.pid = -1;
      if (c.restarts < settings_.max_restarts) {
        ++c.restarts;
        try {
          c.pid = spawn(c);
          spdlog::warn("restarted local worker {} (pid {}, restart {} of {})", c.name, c.pid, c.restarts,
                       settings_.max_restarts);
          any_running = true;
        } catch (const std::exception& e) {
          spdlog::error("cannot restart local worker {}: {}", c.name, e.what());
        }
      }
    }
  }
  if (!any_running && !reported_all_dead_ && !children_.empty()) {
    reported_all_dead_ = true;
    const std::string why = "every spawned worker exited (each restarted " + std::to_string(settings_.max_restarts) +
                            " times); see the logs in " + (settings_.log_dir.empty() ? "(none)" : settings_.log_dir);
    spdlog::error("{}", why);
    if (on_all_dead_) on_all_dead_(why);
  }
}

std::vector<pid_t> WorkerSpawner::pids() const {
  std::lock_guard lock(mutex_);
  std::vector<pid_t> out;
  for (const Child& c : children_)
    if (c.pid > 0) out.push_back(c.pid);
  return out;
}

WorkerSpawner::~WorkerSpawner() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  cv_.notify_all();
  if (watcher_.joinable()) watcher_.join();
  stop_all();
}

void WorkerSpawner::stop_all() {
  for (const Child& c : children_)
    if (c.pid > 0) ::kill(c.pid, SIGTERM);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  for (Child& c : children_) {
    while (c.pid > 0) {
      int status = 0;
      const pid_t r = ::waitpid(c.pid, &status, WNOHANG);
      if (r == c.pid || (r < 0 && errno != EINTR)) break;
      if (std::chrono::steady_clock::now() > deadline) {
        spdlog::warn("local worker pid {} did not stop on SIGTERM; killing it", c.pid);
        ::kill(c.pid, SIGKILL);
        ::waitpid(c.pid, &status, 0);
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    c.pid = -1;
  }
}

}  // namespace privflock
