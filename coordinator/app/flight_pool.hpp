// Where a coordinator's flights run, as its command line says: in-process
// threads, or the DDS worker pool (optionally local flock-worker processes it
// spawns), with the run's progress published on the domain.
#pragma once

#include <memory>
#include <mutex>
#include <string>

#include "common/config.hpp"
#include "coordinator/app/coordinator_options.hpp"
#include "coordinator/app/signal_stopper.hpp"
#include "coordinator/cluster/dds_evaluator.hpp"
#include "coordinator/cluster/evaluator.hpp"
#include "coordinator/cluster/progress_publisher.hpp"
#include "coordinator/cluster/worker_spawner.hpp"

namespace privflock {

// Why the spawned workers are gone, when they all are; it stops the
// evaluator. Shared by the spawner's watcher thread and the run's thread.
class SpawnWatch {
 public:
  void attach(Evaluator* ev);
  void all_dead(const std::string& why);
  // "" while workers are (or may be) running.
  std::string failure() const;

 private:
  mutable std::mutex mutex_;
  Evaluator* evaluator_ = nullptr;  // guarded by mutex_
  std::string why_;                 // guarded by mutex_
};

// Members are destroyed publisher first, spawned workers last; the watch
// lets go of the evaluator before it goes.
struct FlightPool {
  FlightPool() = default;
  FlightPool(FlightPool&&) = default;
  ~FlightPool() {
    if (watch) watch->attach(nullptr);
  }
  std::unique_ptr<SpawnWatch> watch;              // with --spawn-workers
  std::unique_ptr<WorkerSpawner> spawner;         // --spawn-workers
  std::unique_ptr<Evaluator> evaluator;           // local or DDS
  DdsEvaluator* dds = nullptr;                    // evaluator, when on DDS
  std::unique_ptr<ProgressPublisher> publisher;   // on DDS only
};

// Sets up the evaluator for run `run_id` in `dir`. On DDS the participant is
// announced at once, so monitors and workers match well before the first
// flight. Throws std::runtime_error when DDS or a spawned worker cannot start.
FlightPool make_flight_pool(const CoordinatorOptions& o, const Experiment& exp, const std::string& dir,
                            const std::string& run_id);

// With DDS: waits for the workers the options ask for (spawned workers get
// 30 s, or 1 s each when more, then the run starts with those there; --min-workers waits as long as
// it takes). False when a signal stopped the wait.
bool wait_for_workers(FlightPool& pool, const CoordinatorOptions& o, const SignalStopper& stopper);

}  // namespace privflock
