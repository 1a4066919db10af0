// Local flock-worker processes for `flock-coordinator --spawn-workers N`:
// started on this machine, on the loopback-only transports unless a profile
// is given, watched while they run, and stopped (SIGTERM, then SIGKILL after
// a grace period) when the spawner is destroyed.
//
// A spawned worker that exits is logged with its exit status and log file and
// started again, at most max_restarts times; once none is running and none
// may be restarted, on_all_dead is called (once, on the spawner's own thread).
#pragma once

#include <sys/types.h>

#include <condition_variable>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace privflock {

struct SpawnSettings {
  std::string executable;   // flock-worker
  int count = 0;            // processes
  int slots = 1;            // --slots of each
  int domain = 73;          // --domain
  std::string profile;      // --profile ("" = the worker's built-in loopback transports)
  double lease_s = 3.0;     // --lease
  std::string security;     // --security ("" = plain DDS)
  std::string name_prefix;  // worker names: PREFIX-1, PREFIX-2, ...
  std::string log_dir;      // each worker's output goes to LOG_DIR/NAME.log
  int max_restarts = 3;     // per worker, after an unexpected exit
};

class WorkerSpawner {
 public:
  // Called with a one-line reason when no spawned worker is left.
  using AllDead = std::function<void(const std::string& why)>;

  // Starts the workers and watches them; throws std::runtime_error naming the
  // executable when one cannot be started (those already started are stopped).
  explicit WorkerSpawner(const SpawnSettings& settings, AllDead on_all_dead = {});
  // Stops watching, then stops every worker still running: SIGTERM, then SIGKILL after 10 s.
  ~WorkerSpawner();
  WorkerSpawner(const WorkerSpawner&) = delete;
  WorkerSpawner& operator=(const WorkerSpawner&) = delete;

  // Pids of the workers running now. Any thread.
  std::vector<pid_t> pids() const;

 private:
  struct Child {
    std::string name;
    std::string log;
    pid_t pid = -1;  // -1: not running
    int restarts = 0;
  };
  pid_t spawn(const Child& c) const;  // throws std::runtime_error
  void watch();                       // the watcher thread's loop
  void reap_locked();
  void stop_all();

  // Constant after construction.
  const SpawnSettings settings_;
  const AllDead on_all_dead_;

  // Guarded by mutex_ (the watcher thread and the owner's thread).
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::vector<Child> children_;
  bool stopping_ = false;
  bool reported_all_dead_ = false;

  std::thread watcher_;
};

// The flock-worker next to this executable (same folder, or ../worker/ in a
// build tree), else "flock-worker" on PATH.
std::string find_worker_executable();

}  // namespace privflock
