// Local flock-worker processes for `flock-coordinator --spawn-workers N`:
// started on this machine, on the loopback-only transports unless a profile
// is given, and stopped (SIGTERM, then SIGKILL after a grace period) when the
// spawner is destroyed.
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

namespace privflock {

struct SpawnSettings {
  std::string executable;   // flock-worker
  int count = 0;            // processes
  int slots = 1;            // --slots of each
  int domain = 73;          // --domain
  std::string profile;      // --profile ("" = the worker's built-in loopback transports)
  double lease_s = 3.0;     // --lease
  std::string name_prefix;  // worker names: PREFIX-1, PREFIX-2, ...
  std::string log_dir;      // each worker's output goes to LOG_DIR/NAME.log
};

class WorkerSpawner {
 public:
  // Starts the workers; throws std::runtime_error naming the executable when
  // one cannot be started (those already started are stopped).
  explicit WorkerSpawner(const SpawnSettings& settings);
  // Stops every worker still running: SIGTERM, then SIGKILL after 10 s.
  ~WorkerSpawner();
  WorkerSpawner(const WorkerSpawner&) = delete;
  WorkerSpawner& operator=(const WorkerSpawner&) = delete;

  const std::vector<pid_t>& pids() const { return pids_; }

 private:
  void stop_all();
  std::vector<pid_t> pids_;
};

// The flock-worker next to this executable (same folder, or ../worker/ in a
// build tree), else "flock-worker" on PATH.
std::string find_worker_executable();

}  // namespace privflock
