// The evaluator seam (docs/design.md "Where flights run"; pagmo's `bfe`): a batch of flight specs in,
// their results out. The run loop never knows whether flights run on local
// threads (LocalEvaluator) or on a DDS worker pool (DdsEvaluator); because a
// result is a pure function of its spec, both give identical outputs.
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "common/flight.hpp"

namespace privflock {

// One flight to evaluate. task_id is unique within a run and stable across a
// resume (the run loop derives it from its counters).
struct EvalTask {
  std::uint64_t task_id = 0;
  int generation = 0;  // 0 = pretraining
  int index = 0;       // position in its batch
  FlightSpec spec;
};

// What became of one task.
struct EvalOutcome {
  std::uint64_t task_id = 0;
  FlightResult result;  // status error when every attempt failed
  std::string worker;   // who produced the result ("local" in-process)
  int attempts = 1;
};

class Evaluator {
 public:
  virtual ~Evaluator() = default;

  // Called once per finished task, in completion order (any order relative to
  // the batch), serialised: never two calls at once. `done` counts finished
  // tasks of this batch, of `total`.
  using Progress = std::function<void(const EvalOutcome& outcome, std::size_t done, std::size_t total)>;

  // Evaluates every task and returns outcomes in the tasks' order. Blocks until
  // all are done. Never throws for a failing flight (its outcome has status
  // error); throws EvaluationStopped when request_stop() was called first.
  virtual std::vector<EvalOutcome> evaluate(std::span<const EvalTask> tasks, const Progress& progress) = 0;

  // Asks a running evaluate() to return early (Ctrl-C). Any thread may call it.
  virtual void request_stop() = 0;

  // Human-readable description for logs ("2 local threads", "DDS domain 73, 3 workers").
  virtual std::string describe() const = 0;
};

// Thrown by evaluate() after request_stop(): the batch did not finish.
struct EvaluationStopped : std::runtime_error {
  EvaluationStopped() : std::runtime_error("evaluation stopped") {}
};

}  // namespace privflock
