// The co-optimisation (DESIGN.md "One generation, as data"): pretraining, the
// initial population, then generations of offspring → flights → scores →
// reinsertion → one discriminator epoch → record → checkpoint; finally the
// champions are re-simulated at full rate and summary.json is written.
//
// Determinism: everything random derives from the experiment's seed, flights
// are pure functions of their specs, and results are consumed in task order
// (never arrival order), so the outputs depend only on the experiment file —
// not on the evaluator, the worker count, or whether the run was resumed.
#pragma once

#include <functional>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "common/config.hpp"
#include "coordinator/files/checkpoint_file.hpp"
#include "coordinator/cluster/evaluator.hpp"
#include "coordinator/run/progress_display.hpp"
#include "coordinator/run/run_directory.hpp"

namespace privflock {

// A compact view of the run's state for progress publishers (the terminal bar
// and the DDS run-progress topic).
struct RunStatus {
  ProgressSnapshot snapshot;
  double best_privacy = 0;          // P of the best-Υ individual
  double discriminator_loss = 0;
  double flights_per_s = 0;
  std::uint64_t flights_failed = 0;
  std::vector<double> best_flocking_history;  // per finished generation
  std::vector<double> best_genetic_history;
};

class RunLoop {
 public:
  // Called after every flight and every generation (on the run loop's thread
  // or serialised from the evaluator's progress callback).
  using StatusListener = std::function<void(const RunStatus&)>;

  // `experiment` is validated; `dir` is open. The evaluator and display must
  // outlive the loop.
  RunLoop(const Experiment& experiment, RunDirectory& dir, Evaluator& evaluator, ProgressDisplay& display);
  ~RunLoop();

  void add_status_listener(StatusListener l);

  // Continues from a decoded checkpoint. Throws std::runtime_error when the
  // checkpoint belongs to another experiment (the message says which).
  void restore(const CheckpointFile& checkpoint);

  // Runs to the end (or from the restored checkpoint to the end) and returns
  // summary.json's content. Throws EvaluationStopped when stopped; the last
  // checkpoint on disk is then the last completed generation.
  nlohmann::json run();

  // Identity of an experiment for checkpoints: FNV-1a of its resolved JSON.
  static std::string experiment_hash(const Experiment& e);

 private:
  struct State;
  std::unique_ptr<State> s_;
};

}  // namespace privflock
