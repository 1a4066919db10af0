// The dispatch ledger: the bookkeeping of a DDS evaluator (dds_evaluator.hpp)
// without any Fast DDS in it. It knows the workers of the pool and what each
// may take, plans which queued task goes to which worker, tracks every attempt
// until it ends, and decides what each result means. The DDS layer turns
// samples and endpoint matches into calls here and publishes the attempts it
// plans; the caller passes the time (`now`) to every call that needs it, so
// tests run it on a fake clock.
//
// Dispatch is pull-based: a task goes only to a worker that advertised room
// for it (WorkerStatus free_slots / accepting), addressed to that one worker,
// never more than it advertised and never more than its slots + prefetch of
// this run at once, round-robin across workers, free slots before queue places,
// so several runs (different run ids) can share one pool. A result from a
// worker gives back the place its attempt held at once (no waiting for the
// status that follows it), within the worker's slots + prefetch for this run;
// a newer status replaces that reckoning. Queue-ahead
// (prefetch) lets a worker start its next flight the instant one ends. The
// last tasks of a batch (fewer than there are ready workers) are not queued
// ahead: they wait for a free slot. A worker that receives more than it can
// hold hands the surplus back; the task is queued again and that worker gets
// nothing more until it publishes a newer status.
//
// A worker is ready (may get work) when it is alive, not banned, compatible,
// and both its task reader and its result writer are matched with this
// coordinator. Compatible: its calibration digest (WorkerStatus) equals the
// coordinator's (worker/calibration.hpp), so it flies every spec bit for bit
// as the coordinator would; an incompatible worker (another CPU family or
// build, or a publisher without a digest) gets no work, is logged once per
// digest ("worker 'W' incompatible: digest X ≠ coordinator's Y") and is named
// by not_ready_reasons(); its results are dropped.
// Statuses are numbered by the worker; a worker back from a loss, or a new
// participant publishing under the same worker id, starts a fresh numbering.
//
// Failure handling:
// - a worker is lost when not heard from within the lease (no heartbeat), when
//   its result writer or status writer is unmatched, its liveliness is lost,
//   its status instance is disposed or unregistered, or it reports that it
//   stopped: its attempts fail and its tasks are queued again at once;
// - an attempt past its deadline, max(task_timeout_min_s, task_timeout_factor ×
//   expected wall time), fails and its task is queued again (a late result
//   still counts); an attempt that will wait in a worker's queue gets one such
//   deadline more per round of flights ahead of it (queued attempts count as in
//   flight: a lost worker's queued tasks are dispatched again too);
// - results are idempotent by (run id, task id): the first valid ok result wins,
//   later ones are counted as duplicates; results of other runs, of unknown
//   tasks, from workers the task was not sent to or not written by the
//   participant that advertises that worker, or whose content is unusable
//   (ResultReport::problem) are dropped and counted;
// - a task whose attempts failed (error result, malformed result, deadline or
//   worker loss) max_attempts times is finished with status error and the last
//   error;
// - a worker whose results are unusable 3 times in a row gets no more work.
//
// Thread rules: a ledger is not thread-safe. Its owner serialises every call
// (DdsEvaluator holds its state mutex around each one); the one exception is
// outcome(), see there.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <span>
#include <string>
#include <unordered_map>
#include <vector>

#include "common/config.hpp"
#include "common/flight.hpp"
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
  std::uint64_t workers_incompatible = 0;  // workers refused for their calibration digest (once per worker and digest)
  std::uint64_t dropped_incompatible = 0;  // results from workers refused for their digest
  // Set by DdsEvaluator::counters(), not by the ledger: samples on the wire,
  // each carrying one or more tasks or results (idl/flight.idl FlightTasks, FlightResults).
  std::uint64_t task_samples = 0;    // FlightTasks samples written
  std::uint64_t result_samples = 0;  // FlightResults samples taken (valid data)
};

// One WorkerStatus sample, as the ledger reads it.
struct WorkerReport {
  std::string worker_id;
  std::string host;         // for the log only
  std::string participant;  // key of the participant that wrote it (GUID prefix)
  std::string instance;     // key of its status instance, as status_instance_gone() names it
  std::uint64_t sequence = 0;  // the worker's numbering of its statuses
  std::uint32_t slots = 0;
  std::uint32_t prefetch = 0;    // tasks it queues beyond its slots
  std::uint32_t busy = 0;        // tasks it holds (running + queued), all runs
  std::uint32_t free_slots = 0;  // slots free now
  std::uint32_t accepting = 0;   // tasks it takes now (free slots + free queue places); 0 with free_slots 0 too
                                 // means an older publisher: read as free_slots
  bool stopped = false;          // it reports that it stopped
  std::uint64_t calibration_digest = 0;  // its reference flight's digest; 0: none advertised
};

enum class ResultKind { ok, error, handed_back };

// One FlightResult sample, as the ledger reads it.
struct ResultReport {
  std::string run_id;
  std::uint64_t task_id = 0;
  std::uint32_t attempt = 0;
  std::string worker_id;    // the worker it claims to come from
  std::string participant;  // key of the participant that wrote it
  ResultKind kind = ResultKind::ok;
  std::string error;  // why, unless ok
  // Why the result's content cannot be used for a task of `expected_robots`
  // robots and `expected_samples` observation samples (< 0: any), or "" when
  // it can. Called only for a result of a task in the batch; empty: usable.
  std::function<std::string(int expected_robots, int expected_samples)> problem;
  // The result's content. Called once, only for the ok result that finishes a
  // task; empty: a default FlightResult.
  std::function<FlightResult()> content;
};

// An attempt the ledger made; its caller publishes it as a flight task.
struct PlannedAttempt {
  std::size_t position = 0;  // of the task in the batch given to begin_batch()
  std::string worker_id;     // the worker it is addressed to
  std::uint32_t attempt = 0; // 1 for a task's first attempt
};

class DispatchLedger {
 public:
  using Clock = std::chrono::steady_clock;
  // Observation samples S an ok result of `spec` must carry; < 0 skips the check.
  using ExpectedSamples = std::function<int(const FlightSpec& spec)>;

  // The ledger of run `run_id`; `cluster` gives the lease, the deadlines and
  // max_attempts; `expected_samples` (may be empty: no check) is asked once
  // per task when its batch begins. `calibration_digest` is the coordinator's
  // own (calibration().digest): only workers advertising it get work; 0 skips
  // the check (tests that do not care).
  DispatchLedger(std::string run_id, const ClusterConfig& cluster, ExpectedSamples expected_samples,
                 std::uint64_t calibration_digest = 0);

  // ---- Workers (called from the DDS listeners) ----

  // Takes in a worker status received at `now`: a new worker joins, a known
  // one is heard from (its lease restarts) and its advertised room replaces
  // the old; a stopped one is lost. A status numbered below the newest of the
  // same live participant is out of order and ignored. A worker whose digest
  // differs from the coordinator's is refused (see the header comment); one
  // that turns incompatible has its live attempts dispatched again.
  void record_status(const WorkerReport& report, Clock::time_point now);
  // The status instance `instance` was disposed or unregistered: its worker left.
  void status_instance_gone(const std::string& instance);
  // Endpoint matches of participant `participant` (counted; a worker is ready
  // only while both its task reader and its result writer are matched).
  void task_reader_matched(const std::string& participant);
  void task_reader_unmatched(const std::string& participant);
  void result_writer_matched(const std::string& participant);
  // Its last result writer went: its workers are lost.
  void result_writer_unmatched(const std::string& participant);
  // Its status writer went: its workers are lost.
  void status_writer_unmatched(const std::string& participant);
  // Its status writer's liveliness was lost: its workers are lost.
  void liveliness_lost(const std::string& participant);

  // Loses the workers last heard from more than the lease before `now`, then
  // fails the attempts whose deadline is `now` or earlier (their tasks are
  // queued again or fail for good). Called by the evaluating thread before
  // each planning, and by DdsEvaluator::wait_for_workers() / ready_workers().
  void apply_timeouts(Clock::time_point now);

  // ---- The batch (called by the evaluating thread) ----

  // Starts a batch: every task queued, none finished. `tasks` must outlive the
  // batch (until end_batch() or abandon_batch()).
  void begin_batch(std::span<const EvalTask> tasks);
  // Makes attempts of queued tasks on workers with room, as of `now`, and
  // returns them for the caller to publish (each is live from here on:
  // counted in flight and given its deadline). Round-robin over the workers
  // with room, starting one further each call, one task per worker per round:
  // first into free slots, then into queue places while at least as many
  // tasks are queued as there are ready workers. Empty when nothing fits.
  std::vector<PlannedAttempt> plan_attempts(Clock::time_point now);
  // Takes in a result (from the result listener): finishes its task, fails or
  // hands back its attempt, or drops it, and counts what it did (see the
  // header comment). Finished tasks show up in take_finished().
  void record_result(const ResultReport& result);
  // Batch positions of the tasks finished since the last call, in finishing order.
  std::vector<std::size_t> take_finished();
  // The outcome of the finished task at `position`. It does not change until
  // the batch ends, so the evaluating thread may read it without holding the
  // lock that serialises the other calls.
  const EvalOutcome& outcome(std::size_t position) const;
  // Ends a batch whose tasks all finished: their outcomes in task order. Later
  // results for these tasks count as duplicates.
  std::vector<EvalOutcome> end_batch();
  // Ends a batch that did not finish (evaluation stopped). Its live attempts
  // stay counted on their workers until those workers are lost.
  void abandon_batch();

  // ---- Queries (any thread, serialised like every other call) ----

  // Workers ready to take work (alive, not banned, compatible, both endpoints matched).
  int ready_workers() const;
  // Alive workers refused for their calibration digest, by id.
  std::vector<std::string> incompatible_workers() const;
  // Slots of the ready workers.
  int ready_slots() const;
  // Tasks of the batch waiting for a worker.
  std::size_t queued_tasks() const;
  // Tasks worker `worker_id` said it holds (running + queued) in its newest
  // status; 0 for a worker never heard of.
  std::uint32_t tasks_held_by(const std::string& worker_id) const;
  // Why the workers that are alive but not ready are not, for the waiting log
  // (" 'w1': task reader unmatched;", " 'w2': incompatible (digest X ≠ Y);"...; "" when none).
  std::string not_ready_reasons() const;
  // Whether any worker status ever came from participant `participant`.
  bool heard_from(const std::string& participant) const;
  // Event counts since construction.
  const DdsEvaluatorCounters& counters() const { return counters_; }

 private:
  struct Worker {
    std::string participant;          // key of its participant ("" until known)
    std::string instance;             // key of its status instance
    std::uint64_t last_sequence = 0;  // of the newest status
    std::uint32_t slots = 0;
    std::uint32_t prefetch = 0;
    std::uint32_t busy = 0;
    std::uint32_t free_slots = 0;     // as advertised in the newest status
    std::uint32_t accepting = 0;      // same status
    std::uint32_t sent_since_status = 0;       // attempts made after that status arrived
    std::uint32_t returned_since_status = 0;   // results of its attempts received after that status
    std::uint64_t blocked_until_sequence = 0;  // after a hand-back: nothing until a newer status
    int in_flight = 0;                // live attempts of this run on it
    int malformed_streak = 0;         // unusable results in a row
    std::uint64_t digest = 0;         // calibration digest of the newest status
    std::optional<std::uint64_t> refused_digest;  // digest last logged as incompatible
    bool alive = false;
    bool banned = false;
    Clock::time_point last_heard;
  };

  struct Attempt {
    std::string worker;
    Clock::time_point deadline;
    double allowed_s = 0;  // deadline - dispatch time
  };

  struct TaskState {
    const EvalTask* task = nullptr;
    int expected_robots = 0;
    int expected_samples = -1;
    double sim_s = 0;  // simulated seconds of the flight
    bool done = false;
    bool queued = false;
    std::uint32_t attempts_made = 0;
    std::map<std::uint32_t, Attempt> live;  // attempt number -> where and until when
    std::set<std::uint32_t> failed;         // attempt numbers that failed
    std::set<std::string> sent_to;          // workers any attempt went to
    std::string last_error;
    EvalOutcome outcome;
  };

  bool is_ready(const Worker& w) const;
  bool incompatible(const Worker& w) const;
  int room(const Worker& w) const;
  int slot_room(const Worker& w) const;
  double deadline_s(const TaskState& t) const;
  double attempt_deadline_s(const TaskState& t, const Worker& w) const;

  void lose_participant(const std::string& participant, const char* why);
  void lose_worker(const std::string& id, Worker& w, const std::string& why);
  int requeue_attempts_on(const std::string& id, Worker& w, const std::string& why);
  void refuse_if_incompatible(const std::string& id, Worker& w);
  void fail_attempt(std::size_t position, std::uint32_t attempt, std::string error);
  void requeue_or_fail(std::size_t position);
  void end_attempt(TaskState& t, std::uint32_t attempt);
  void expire_attempts(Clock::time_point now);

  void credit_return(Worker& w);
  void deal(const std::vector<std::string>& ids, bool queue_places, std::size_t min_queued, Clock::time_point now,
            std::vector<PlannedAttempt>& out);
  PlannedAttempt make_attempt(const std::string& id, Worker& w, Clock::time_point now);

  Worker* advertiser(const std::string& worker_id, const std::string& participant);
  void drop_unknown_task(const ResultReport& r);
  void drop_malformed(std::size_t position, const ResultReport& r, Worker* worker, const std::string& problem);
  void take_hand_back(std::size_t position, const ResultReport& r, Worker& worker);
  void take_error(std::size_t position, const ResultReport& r);
  void accept(std::size_t position, const ResultReport& r);

  const std::string run_id_;
  const ClusterConfig cluster_;
  const ExpectedSamples expected_samples_;
  const std::uint64_t digest_;  // the coordinator's calibration digest; 0: no check

  std::map<std::string, Worker> workers_;                 // by worker id
  std::map<std::string, int> task_readers_;               // participant -> matched task readers
  std::map<std::string, int> result_writers_;             // participant -> matched result writers
  std::vector<TaskState> batch_;                          // the current batch's tasks
  std::unordered_map<std::uint64_t, std::size_t> index_;  // task id -> batch position
  std::deque<std::size_t> queue_;                         // batch positions waiting for a worker
  std::vector<std::size_t> finished_;                     // batch positions finished, not yet taken
  std::set<std::uint64_t> completed_;                     // task ids finished in earlier batches
  std::size_t round_robin_ = 0;                           // rotation of the next planning
  double measured_s_per_sim_s_ = 0;                       // wall seconds per simulated second (moving average)
  std::uint64_t measured_count_ = 0;                      // ok results measured
  DdsEvaluatorCounters counters_;
};

}  // namespace privflock
