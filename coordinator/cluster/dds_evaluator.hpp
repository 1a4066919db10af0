// The DDS evaluator: a batch of flights dispatched to a pool of `flock-worker`
// processes (docs/design.md "DDS"). Same outputs as LocalEvaluator (a result is a
// pure function of its spec); only speed and fault tolerance differ.
//
// In short: pull-based dispatch (a task goes only to a worker that advertised
// room for it, round-robin, free slots before queue places, so several runs
// can share one pool); a lost worker's or a late attempt's task is dispatched
// again; results are idempotent per (run id, task id), and rogue or malformed
// ones are dropped and counted; a task fails after max_attempts failed
// attempts; a worker whose calibration digest differs from this process's
// gets no flights (it would fly them differently). The full rules, and the bookkeeping that applies them, are in
// dispatch_ledger.hpp; this class is the Fast DDS layer around that ledger:
// the attempts one planning gives a worker go out in one FlightTasks sample,
// and every result of a FlightResults sample is taken in, in order.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "common/config.hpp"
#include "common/dds.hpp"
#include "coordinator/cluster/dispatch_ledger.hpp"
#include "coordinator/cluster/evaluator.hpp"

namespace privflock {

// counters() returns the ledger's DdsEvaluatorCounters (dispatch_ledger.hpp)
// with this layer's sample counts.
class DdsEvaluator final : public Evaluator {
 public:
  // Observation samples S an ok result of `spec` must carry; < 0 skips the check.
  using ExpectedSamples = std::function<int(const FlightSpec& spec)>;

  // Joins the domain `participant` names as the coordinator of run `run_id`
  // (must not contain a quote). `cluster` gives the lease, deadlines and
  // attempts. Throws std::runtime_error when DDS cannot be set up. Its
  // participant starts announcing itself at the first evaluate(),
  // wait_for_workers(), ready_workers() or incompatible_workers() (or
  // participant().enable()), so endpoints added on participant() before then
  // exist before discovery starts.
  DdsEvaluator(const dds::ParticipantSettings& participant, std::string run_id, const ClusterConfig& cluster,
               ExpectedSamples expected_samples);
  // Same, with a fixed expected sample count (< 0: no check).
  DdsEvaluator(const dds::ParticipantSettings& participant, std::string run_id, const ClusterConfig& cluster,
               int expected_samples = -1);
  ~DdsEvaluator() override;

  // See Evaluator. Waits (logging "waiting for workers on domain D ..." every
  // 10 s) while no worker is there. One evaluate() at a time.
  std::vector<EvalOutcome> evaluate(std::span<const EvalTask> tasks, const Progress& progress) override;
  void request_stop() override;
  std::string describe() const override;

  // Blocks until at least `min_workers` workers are ready to take work or
  // `timeout` passes, logging "waiting for workers on domain D ..." every few
  // seconds. True when they are there. Any thread.
  bool wait_for_workers(std::chrono::duration<double> timeout, int min_workers = 1);

  // Workers currently alive, ready and not banned (applies pending losses first). Any thread.
  int ready_workers() const;
  // Tasks that worker said it holds (running + queued) in its newest status.
  std::uint32_t tasks_held_by(const std::string& worker_id) const;
  // Alive workers refused because their calibration digest is not this
  // process's (worker/calibration.hpp), by id. Any thread; enables the
  // participant, as ready_workers() does.
  std::vector<std::string> incompatible_workers() const;
  // Why workers are missing, as the waiting logs say it: those heard from but
  // not ready (" 'w1': task reader unmatched;") and worker processes
  // discovered on the domain for more than two leases with no status from
  // them (" 'flock-worker w2' on the domain for 12 s, no worker status from
  // it;"); "" when none.
  std::string missing_workers() const;
  DdsEvaluatorCounters counters() const;

  // The participant, e.g. for a ProgressPublisher on the same domain (create
  // it before the participant is enabled, see the constructor).
  dds::Participant& participant();

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace privflock
