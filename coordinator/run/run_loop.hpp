// The co-optimisation (docs/design.md "One generation, as data"): pretraining,
// the initial population, then generations of offspring → flights → scores →
// reinsertion → one discriminator epoch → record → checkpoint; finally the
// champions are re-simulated at full rate and summary.json is written. The
// loop only sequences these phases: tasks come from flight_tasks.hpp, scores
// from flight_scoring.hpp, survivors and champions live in
// population_book.hpp, records take their shape in run_records.hpp and
// checkpoints in run_checkpoint.hpp.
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
#include "coordinator/cluster/evaluator.hpp"
#include "coordinator/files/checkpoint_file.hpp"
#include "coordinator/run/progress_display.hpp"
#include "coordinator/run/run_directory.hpp"
#include "coordinator/run/run_status.hpp"

namespace privflock {

class RunLoop {
 public:
  // Called after every flight and every generation, and once with phase
  // finished at the end (on the run loop's thread or serialised from the
  // evaluator's progress callback).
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

 private:
  struct State;
  std::unique_ptr<State> s_;
};

}  // namespace privflock
