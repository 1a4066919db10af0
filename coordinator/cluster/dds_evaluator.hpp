// The DDS evaluator: a batch of flights dispatched to a pool of `flock-worker`
// processes (DESIGN.md "DDS"). Same outputs as LocalEvaluator (a result is a
// pure function of its spec); only speed and fault tolerance differ.
//
// Dispatch is pull-based: a task goes only to a worker that advertised room
// for it (WorkerStatus free_slots / accepting), addressed to that one worker,
// never more than it advertised and never more than its slots + prefetch of
// this run at once, round-robin across workers, free slots before queue places,
// so several runs (different run ids) can share one pool. Queue-ahead
// (prefetch) lets a worker start its next flight the instant one ends. A
// worker that receives more than it can hold hands the surplus back; the task
// is queued again.
//
// Failure handling:
// - a worker not heard from within the lease (no heartbeat, or Fast DDS reports
//   its writers lost) is dead: its tasks are dispatched again at once;
// - an attempt past its deadline, max(task_timeout_min_s, task_timeout_factor ×
//   expected wall time), is dispatched again (a late result still counts); an
//   attempt that will wait in a worker's queue gets one such deadline more per
//   round of flights ahead of it (queued attempts count as in flight: a lost
//   worker's queued tasks are dispatched again too);
// - results are idempotent by (run id, task id): the first valid ok result wins,
//   later ones are counted as duplicates; results of other runs, of unknown
//   tasks, from workers the task was not sent to, or failing result_problem()
//   are dropped and counted;
// - a task whose attempts failed (error result, malformed result, deadline or
//   worker death) max_attempts times is returned with status error;
// - a worker whose results fail validation 3 times in a row gets no more work.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "common/config.hpp"
#include "common/dds.hpp"
#include "coordinator/cluster/evaluator.hpp"

namespace privflock {

// Event counts since construction, for logs and tests.
struct DdsEvaluatorCounters {
  std::uint64_t dispatched = 0;         // task attempts sent
  std::uint64_t redispatched = 0;       // attempts sent again after a loss, a deadline, an error or a hand-back
  std::uint64_t handed_back = 0;        // RESULT_HANDED_BACK received for a live attempt
  std::uint64_t accepted = 0;           // ok results accepted (one per finished task)
  std::uint64_t failed_attempts = 0;    // error results, malformed results from the assignee, deadlines, losses
  std::uint64_t timeouts = 0;           // attempts past their deadline
  std::uint64_t duplicates = 0;         // results for tasks already finished
  std::uint64_t stale = 0;              // error / hand-back results for attempts no longer live
  std::uint64_t dropped_unknown = 0;    // results for tasks of this run not in the batch, or from a non-assignee
  std::uint64_t dropped_other_run = 0;  // results carrying another run id (normal on a shared pool)
  std::uint64_t dropped_malformed = 0;  // results failing result_problem()
  std::uint64_t workers_lost = 0;       // workers declared dead
  std::uint64_t workers_banned = 0;     // workers given no more work after malformed results
};

class DdsEvaluator final : public Evaluator {
 public:
  // Observation samples S an ok result of `spec` must carry; < 0 skips the check.
  using ExpectedSamples = std::function<int(const FlightSpec& spec)>;

  // Joins the domain `participant` names as the coordinator of run `run_id`
  // (must not contain a quote). `cluster` gives the lease, deadlines and
  // attempts. Throws std::runtime_error when DDS cannot be set up. Its
  // participant starts announcing itself at the first evaluate(),
  // wait_for_workers() or ready_workers() (or participant().enable()), so
  // endpoints added on participant() before then exist before discovery starts.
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
  DdsEvaluatorCounters counters() const;

  // The participant, e.g. for a ProgressPublisher on the same domain (create
  // it before the participant is enabled, see the constructor).
  dds::Participant& participant();

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace privflock
