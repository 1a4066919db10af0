// Helpers for process-level cluster tests and benchmarks: short flights, real
// `flock-worker` processes, bitwise comparison of results. Every caller runs
// inside tests/netns-run.sh (ctest does) and uses its own DDS domain.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "common/wire.hpp"
#include "coordinator/cluster/evaluator.hpp"
#include "worker/simulator.hpp"

extern char** environ;

namespace privflock::testing {

// A batch of short flights (flocking_s, settle 5 s, 9 robots; ~0.1 s each).
inline std::vector<EvalTask> short_flights(int count, std::uint64_t first_task_id, double flocking_s = 20.0,
                                           std::uint64_t seed = 7) {
  std::vector<EvalTask> tasks;
  for (int i = 0; i < count; ++i) {
    EvalTask t;
    t.task_id = first_task_id + static_cast<std::uint64_t>(i);
    t.generation = 1;
    t.index = i;
    t.spec.flight.robots = 9;
    t.spec.flight.flocking_s = flocking_s;
    t.spec.flight.settle_s = std::min(5.0, flocking_s / 2);
    t.spec.flight.trajectory = static_cast<TrajectoryKind>(i % 3);
    t.spec.genes = hand_tuned_genes(-0.5 + 0.125 * i, 0.25);
    t.spec.seed = seed * 1000 + static_cast<std::uint64_t>(i);
    tasks.push_back(t);
  }
  return tasks;
}

// Expected observation samples of a spec (-1 when the spec is invalid).
inline int expected_samples(const FlightSpec& spec) {
  try {
    return make_schedule(spec).observation_samples;
  } catch (const std::exception&) {
    return -1;
  }
}

// "" when `a` and `b` are bit-identical flight results (wall time aside).
inline std::string result_difference(const FlightResult& a, const FlightResult& b) {
  if (a.status != b.status) return "status differs (" + a.error + " | " + b.error + ")";
  if (a.leader_id != b.leader_id) return "leader differs";
  if (a.robots != b.robots || a.observation_samples != b.observation_samples) return "shape differs";
  const auto sa = to_idl(a).stats(), sb = to_idl(b).stats();
  if (sa.size() != sb.size() || std::memcmp(sa.data(), sb.data(), sa.size() * sizeof(double)) != 0)
    return "stats differ";
  if (a.observations.size() != b.observations.size() ||
      std::memcmp(a.observations.data(), b.observations.data(), a.observations.size() * sizeof(float)) != 0)
    return "observations differ";
  return "";
}

// One flock-worker child process; killed (SIGKILL) on destruction if still running.
class WorkerProcess {
 public:
  WorkerProcess(const std::string& exe, int domain, const std::string& name, int slots, double lease_s,
                const std::string& log_dir)
      : WorkerProcess({exe, "--domain", std::to_string(domain), "--name", name, "--slots", std::to_string(slots),
                       "--lease", std::to_string(lease_s)},
                      log_dir, name) {}
  // Any program: args[0] is the executable; output goes to LOG_DIR/LOG_NAME.log.
  WorkerProcess(std::vector<std::string> args, const std::string& log_dir, const std::string& log_name) {
    std::filesystem::create_directories(log_dir);
    log_ = log_dir + "/" + log_name + ".log";
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, log_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&fa, 1, 2);
    if (posix_spawn(&pid_, args[0].c_str(), &fa, nullptr, argv.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&fa);
  }
  ~WorkerProcess() {
    if (pid_ > 0 && !exited_) {
      ::kill(pid_, SIGKILL);
      int st = 0;
      waitpid(pid_, &st, 0);
    }
  }
  WorkerProcess(const WorkerProcess&) = delete;
  WorkerProcess& operator=(const WorkerProcess&) = delete;

  bool started() const { return pid_ > 0; }
  pid_t pid() const { return pid_; }
  void signal(int sig) const { ::kill(pid_, sig); }
  // Waits up to `timeout` for the exit; its exit code, or -1 (killed by a signal / still running).
  int wait_exit(std::chrono::seconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
      int st = 0;
      if (waitpid(pid_, &st, WNOHANG) == pid_) {
        exited_ = true;
        return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return -1;
  }
  bool running() {
    if (exited_) return false;
    int st = 0;
    if (waitpid(pid_, &st, WNOHANG) == pid_) exited_ = true;
    return !exited_;
  }
  const std::string& log() const { return log_; }

 private:
  pid_t pid_ = -1;
  bool exited_ = false;
  std::string log_;
};

// Removes Fast DDS shared-memory files left by killed processes.
inline void clean_shm() { [[maybe_unused]] int rc = std::system("fastdds shm clean >/dev/null 2>&1"); }

}  // namespace privflock::testing
