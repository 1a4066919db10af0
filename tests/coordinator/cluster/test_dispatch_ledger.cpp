// The dispatch ledger on a fake clock: planning, worker loss, deadlines,
// hand-backs and the treatment of every kind of result, without Fast DDS.
#include "coordinator/cluster/dispatch_ledger.hpp"

#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <spdlog/sinks/ringbuffer_sink.h>
#include <spdlog/spdlog.h>

namespace privflock {
namespace {

using namespace std::chrono_literals;
using Clock = DispatchLedger::Clock;

const std::string kRun = "run-1";
// The fake clock's start; tests add durations to it.
const Clock::time_point t0 = Clock::time_point{} + 1h;

ClusterConfig cluster(double lease_s = 3.0, int max_attempts = 3) {
  ClusterConfig c;
  c.lease_s = lease_s;
  c.task_timeout_min_s = 30.0;
  c.task_timeout_factor = 2.0;
  c.max_attempts = max_attempts;
  return c;
}

// Flights of 100 simulated seconds: 20 s expected at the assumed speed, so every
// deadline is the 30 s minimum (per round of flights ahead).
std::vector<EvalTask> make_tasks(int n, std::uint64_t first_id = 1) {
  std::vector<EvalTask> tasks(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    EvalTask& t = tasks[static_cast<std::size_t>(i)];
    t.task_id = first_id + static_cast<std::uint64_t>(i);
    t.index = i;
    t.spec.flight.robots = 4;
    t.spec.flight.climb_s = 3;
    t.spec.flight.random_velocity_s = 3;
    t.spec.flight.flocking_s = 94;
  }
  return tasks;
}

std::string participant_of(const std::string& worker) { return "P-" + worker; }

class Ledger : public ::testing::Test {
 protected:
  void make(ClusterConfig c, std::uint64_t digest = 0) {
    ledger = std::make_unique<DispatchLedger>(kRun, c, nullptr, digest);
  }
  void SetUp() override { make(cluster()); }

  void begin(int n, std::uint64_t first_id = 1) {
    tasks = make_tasks(n, first_id);
    ledger->begin_batch(tasks);
  }

  // A status of `worker`: `free` slots free, `accepting` tasks taken now, `busy` held.
  void status(const std::string& worker, std::uint64_t seq, std::uint32_t slots, std::uint32_t prefetch,
              std::uint32_t free, std::uint32_t accepting, std::uint32_t busy, Clock::time_point now,
              const std::string& participant = "") {
    WorkerReport r;
    r.worker_id = worker;
    r.host = "host";
    r.participant = participant.empty() ? participant_of(worker) : participant;
    r.instance = "I-" + r.participant;
    r.sequence = seq;
    r.slots = slots;
    r.prefetch = prefetch;
    r.free_slots = free;
    r.accepting = accepting;
    r.busy = busy;
    r.calibration_digest = digests[worker];
    ledger->record_status(r, now);
  }

  void match(const std::string& participant) {
    ledger->task_reader_matched(participant);
    ledger->result_writer_matched(participant);
  }

  // An idle worker joins at `now` (status numbered `seq`, both endpoints matched).
  void join(const std::string& worker, std::uint32_t slots, std::uint32_t prefetch, Clock::time_point now,
            std::uint64_t seq = 1) {
    status(worker, seq, slots, prefetch, slots, slots + prefetch, 0, now);
    match(participant_of(worker));
  }

  // The answer of `worker` to attempt `attempt` of the task at `position`;
  // an ok one carries `marker` as its leader id.
  ResultReport result(std::size_t position, std::uint32_t attempt, const std::string& worker,
                      ResultKind kind = ResultKind::ok, int marker = 0) {
    ResultReport r;
    r.run_id = kRun;
    r.task_id = tasks[position].task_id;
    r.attempt = attempt;
    r.worker_id = worker;
    r.participant = participant_of(worker);
    r.kind = kind;
    if (kind != ResultKind::ok) r.error = "boom";
    r.content = [marker] {
      FlightResult f;
      f.leader_id = marker;
      return f;
    };
    return r;
  }
  ResultReport answer(const PlannedAttempt& p, ResultKind kind = ResultKind::ok, int marker = 0) {
    return result(p.position, p.attempt, p.worker_id, kind, marker);
  }

  static std::map<std::string, int> per_worker(const std::vector<PlannedAttempt>& planned) {
    std::map<std::string, int> n;
    for (const auto& p : planned) ++n[p.worker_id];
    return n;
  }

  const DdsEvaluatorCounters& counters() const { return ledger->counters(); }

  std::unique_ptr<DispatchLedger> ledger;
  std::vector<EvalTask> tasks;
  std::map<std::string, std::uint64_t> digests;  // calibration digest each worker advertises (default 0: none)
};

// Log lines at warning level and above while it lives.
class LogCapture {
 public:
  LogCapture() : sink_(std::make_shared<spdlog::sinks::ringbuffer_sink_mt>(1000)) {
    spdlog::default_logger()->sinks().push_back(sink_);
  }
  ~LogCapture() { spdlog::default_logger()->sinks().pop_back(); }
  int count(const std::string& text) const {
    int n = 0;
    for (const auto& line : sink_->last_formatted()) n += line.find(text) != std::string::npos;
    return n;
  }

 private:
  std::shared_ptr<spdlog::sinks::ringbuffer_sink_mt> sink_;
};

// A worker gets nothing until its status and both endpoints are in, then up to slots + prefetch, then what it frees.
TEST_F(Ledger, JoinedWorkerGetsWorkUpToItsRoom) {
  begin(10);
  status("A", 1, 2, 1, 2, 3, 0, t0);
  EXPECT_TRUE(ledger->plan_attempts(t0).empty()) << "no endpoint matched yet";
  ledger->task_reader_matched(participant_of("A"));
  EXPECT_TRUE(ledger->plan_attempts(t0).empty()) << "result writer not matched yet";
  EXPECT_EQ(ledger->ready_workers(), 0);
  EXPECT_NE(ledger->not_ready_reasons().find("result writer unmatched"), std::string::npos);
  ledger->result_writer_matched(participant_of("A"));
  EXPECT_EQ(ledger->ready_workers(), 1);

  const auto first = ledger->plan_attempts(t0);
  ASSERT_EQ(first.size(), 3u) << "2 slots + 1 queue place";
  EXPECT_TRUE(ledger->plan_attempts(t0).empty()) << "room used up";
  EXPECT_EQ(ledger->queued_tasks(), 7u);
  EXPECT_EQ(counters().dispatched, 3u);

  ledger->record_result(answer(first[0]));
  status("A", 2, 2, 1, 1, 1, 2, t0 + 1s);  // one flight done: one slot free, queue full again
  const auto second = ledger->plan_attempts(t0 + 1s);
  ASSERT_EQ(second.size(), 1u);
  EXPECT_EQ(second[0].worker_id, "A");
  EXPECT_EQ(second[0].attempt, 1u);
}

// A result gives its place back at once (before the worker's next status), never beyond slots + prefetch;
// the next status replaces the reckoning, and a result that status already counted earns at most a hand-back.
TEST_F(Ledger, ResultFreesItsPlaceBeforeTheNextStatus) {
  begin(10);
  join("A", 1, 1, t0);
  const auto first = ledger->plan_attempts(t0);
  ASSERT_EQ(first.size(), 2u) << "1 slot + 1 queue place";
  ledger->record_result(answer(first[0]));
  const auto refill = ledger->plan_attempts(t0 + 1ms);
  ASSERT_EQ(refill.size(), 1u) << "the finished flight's place, without a status";
  EXPECT_EQ(refill[0].worker_id, "A");
  EXPECT_TRUE(ledger->plan_attempts(t0 + 1ms).empty()) << "still within slots + prefetch";
  // The status published after that result: one slot running, one queued, nothing accepted.
  status("A", 2, 1, 1, 0, 0, 2, t0 + 2ms);
  EXPECT_TRUE(ledger->plan_attempts(t0 + 2ms).empty());
  ledger->record_result(answer(first[1]));
  EXPECT_EQ(ledger->plan_attempts(t0 + 3ms).size(), 1u);
  ledger->record_result(answer(refill[0]));
  ledger->record_result(answer(refill[0]));  // a duplicate frees nothing more than the cap allows
  EXPECT_LE(ledger->plan_attempts(t0 + 4ms).size(), 1u);
  EXPECT_EQ(counters().handed_back, 0u);
}

// Free slots on every worker are filled before any queue place.
TEST_F(Ledger, FreeSlotsBeforeQueuePlaces) {
  begin(5);
  status("A", 1, 2, 2, 0, 2, 2, t0);  // both slots busy (another run), 2 queue places free
  match(participant_of("A"));
  join("B", 2, 2, t0);                // idle
  const auto planned = ledger->plan_attempts(t0);
  ASSERT_EQ(planned.size(), 4u);
  EXPECT_EQ(planned[0].worker_id, "B");
  EXPECT_EQ(planned[1].worker_id, "B");
  EXPECT_EQ(per_worker(planned), (std::map<std::string, int>{{"A", 1}, {"B", 3}}));
  EXPECT_EQ(ledger->queued_tasks(), 1u) << "the last one is not queued ahead";
}

// tasks_held_by is the newest status's count of held tasks (0 for a stranger).
TEST_F(Ledger, TasksHeldByIsTheNewestStatus) {
  begin(2);
  EXPECT_EQ(ledger->tasks_held_by("A"), 0u);
  status("A", 1, 1, 3, 0, 3, 1, t0);
  EXPECT_EQ(ledger->tasks_held_by("A"), 1u);
  status("A", 2, 1, 3, 0, 1, 3, t0);
  EXPECT_EQ(ledger->tasks_held_by("A"), 3u);
  EXPECT_EQ(ledger->tasks_held_by("B"), 0u);
}

// One task per worker per round, and each planning starts one worker further.
TEST_F(Ledger, RoundRobinAcrossWorkers) {
  for (const char* w : {"A", "B", "C"}) join(w, 4, 0, t0);
  begin(3);
  const auto planned = ledger->plan_attempts(t0);
  EXPECT_EQ(per_worker(planned), (std::map<std::string, int>{{"A", 1}, {"B", 1}, {"C", 1}}));
  for (const auto& p : planned) ledger->record_result(answer(p));
  ledger->end_batch();

  std::vector<std::string> first_choice;
  for (std::uint64_t batch = 0; batch < 4; ++batch) {
    begin(1, 100 + batch);
    const auto one = ledger->plan_attempts(t0);
    ASSERT_EQ(one.size(), 1u);
    first_choice.push_back(one[0].worker_id);
    ledger->record_result(answer(one[0]));
    ledger->end_batch();
  }
  EXPECT_EQ(first_choice, (std::vector<std::string>{"B", "C", "A", "B"}));
}

// With fewer tasks left than ready workers, the rest wait for a free slot instead of queueing behind a flight.
TEST_F(Ledger, TailOfBatchNotQueuedAhead) {
  join("A", 1, 1, t0);
  join("B", 1, 1, t0);
  begin(3);
  const auto planned = ledger->plan_attempts(t0);
  EXPECT_EQ(per_worker(planned), (std::map<std::string, int>{{"A", 1}, {"B", 1}}));
  EXPECT_EQ(ledger->queued_tasks(), 1u) << "both still have a queue place, but the last task waits";

  const auto& on_a = planned[0].worker_id == "A" ? planned[0] : planned[1];
  ledger->record_result(answer(on_a));
  status("A", 2, 1, 1, 1, 2, 0, t0 + 1s);
  const auto next = ledger->plan_attempts(t0 + 1s);
  ASSERT_EQ(next.size(), 1u);
  EXPECT_EQ(next[0].worker_id, "A") << "the worker that freed a slot takes it";
}

// A worker silent for longer than the lease is lost and its attempts go elsewhere at once, long before their deadline.
TEST_F(Ledger, SilentWorkerIsLostAtTheLease) {
  join("A", 1, 0, t0);
  join("B", 2, 0, t0);
  begin(2);
  const auto planned = ledger->plan_attempts(t0);
  ASSERT_EQ(per_worker(planned), (std::map<std::string, int>{{"A", 1}, {"B", 1}}));

  status("B", 2, 2, 0, 1, 1, 1, t0 + 2s);  // B heartbeats, A does not
  ledger->apply_timeouts(t0 + 3s);
  EXPECT_EQ(counters().workers_lost, 0u) << "exactly the lease is not yet past it";
  ledger->apply_timeouts(t0 + 3500ms);
  EXPECT_EQ(counters().workers_lost, 1u);
  EXPECT_EQ(counters().failed_attempts, 1u);
  EXPECT_EQ(counters().timeouts, 0u);
  EXPECT_EQ(ledger->ready_workers(), 1);

  const auto again = ledger->plan_attempts(t0 + 3500ms);
  ASSERT_EQ(again.size(), 1u);
  EXPECT_EQ(again[0].worker_id, "B");
  EXPECT_EQ(again[0].attempt, 2u);
  EXPECT_EQ(counters().redispatched, 1u);
}

// Unmatched result or status writer, lost liveliness, a disposed status or a stopped worker: lost, tasks queued again.
TEST_F(Ledger, LossByUnmatchLivelinessDisposeOrStop) {
  const std::string pa = participant_of("A");
  const std::vector<std::pair<std::string, std::function<void(DispatchLedger&)>>> losses = {
      {"result writer unmatched", [&](DispatchLedger& l) { l.result_writer_unmatched(pa); }},
      {"status writer unmatched", [&](DispatchLedger& l) { l.status_writer_unmatched(pa); }},
      {"liveliness lost", [&](DispatchLedger& l) { l.liveliness_lost(pa); }},
      {"status disposed", [&](DispatchLedger& l) { l.status_instance_gone("I-" + pa); }},
      {"stopped", [&](DispatchLedger& l) {
         WorkerReport r;
         r.worker_id = "A";
         r.participant = pa;
         r.instance = "I-" + pa;
         r.sequence = 2;
         r.stopped = true;
         l.record_status(r, t0);
       }},
  };
  for (const auto& [name, lose] : losses) {
    SCOPED_TRACE(name);
    make(cluster());
    join("A", 1, 0, t0);
    join("B", 1, 0, t0);
    begin(2);
    ASSERT_EQ(ledger->plan_attempts(t0).size(), 2u);
    lose(*ledger);
    EXPECT_EQ(counters().workers_lost, 1u);
    EXPECT_EQ(counters().failed_attempts, 1u);
    EXPECT_EQ(ledger->queued_tasks(), 1u);
    EXPECT_EQ(ledger->ready_workers(), 1);
  }
}

// A participant's second result writer keeps it; an unmatched task reader stops its work without losing it.
TEST_F(Ledger, PartialUnmatchIsNoLoss) {
  join("A", 2, 0, t0);
  ledger->result_writer_matched(participant_of("A"));  // a second result writer
  begin(3);
  const auto planned = ledger->plan_attempts(t0);
  ASSERT_EQ(planned.size(), 2u);
  ledger->result_writer_unmatched(participant_of("A"));
  EXPECT_EQ(counters().workers_lost, 0u);
  ledger->task_reader_unmatched(participant_of("A"));
  EXPECT_EQ(counters().workers_lost, 0u);
  EXPECT_EQ(ledger->ready_workers(), 0);
  for (const auto& p : planned) ledger->record_result(answer(p));
  EXPECT_EQ(counters().accepted, 2u) << "its results still count";
  status("A", 2, 2, 0, 2, 2, 0, t0 + 1s);
  EXPECT_TRUE(ledger->plan_attempts(t0 + 1s).empty()) << "no task reader: no work";
  ledger->task_reader_matched(participant_of("A"));
  EXPECT_EQ(ledger->plan_attempts(t0 + 1s).size(), 1u);
}

// Past its deadline an attempt fails and the task goes out again; the late result still finishes the task.
TEST_F(Ledger, DeadlineRedispatchesAndLateResultStillCounts) {
  make(cluster(600));
  join("A", 1, 0, t0);
  join("B", 1, 0, t0);
  begin(1);
  const auto first = ledger->plan_attempts(t0);
  ASSERT_EQ(first.size(), 1u);
  const std::string slow = first[0].worker_id;
  ledger->apply_timeouts(t0 + 29900ms);
  EXPECT_EQ(counters().timeouts, 0u);
  ledger->apply_timeouts(t0 + 30s);
  EXPECT_EQ(counters().timeouts, 1u);
  EXPECT_EQ(counters().failed_attempts, 1u);
  const auto second = ledger->plan_attempts(t0 + 30s);
  ASSERT_EQ(second.size(), 1u);
  EXPECT_NE(second[0].worker_id, slow);
  EXPECT_EQ(second[0].attempt, 2u);

  ledger->record_result(answer(first[0], ResultKind::ok, 7));
  EXPECT_EQ(ledger->take_finished(), std::vector<std::size_t>{0});
  EXPECT_EQ(counters().accepted, 1u);
  EXPECT_EQ(ledger->outcome(0).worker, slow);
  EXPECT_EQ(ledger->outcome(0).result.leader_id, 7);
  EXPECT_EQ(ledger->outcome(0).attempts, 2);
}

// An attempt queued behind flights gets one deadline more per round of flights ahead of it (other runs' too).
TEST_F(Ledger, QueuedAttemptsGetExtraDeadlinePerRoundAhead) {
  make(cluster(600));
  join("A", 1, 2, t0);
  begin(3);
  ASSERT_EQ(ledger->plan_attempts(t0).size(), 3u);
  ledger->apply_timeouts(t0 + 30s);
  EXPECT_EQ(counters().timeouts, 1u) << "the running one";
  ledger->apply_timeouts(t0 + 59s);
  EXPECT_EQ(counters().timeouts, 1u);
  ledger->apply_timeouts(t0 + 60s);
  EXPECT_EQ(counters().timeouts, 2u) << "one flight ahead";
  ledger->apply_timeouts(t0 + 90s);
  EXPECT_EQ(counters().timeouts, 3u) << "two flights ahead";

  make(cluster(600));
  status("B", 1, 1, 3, 0, 1, 2, t0);  // one slot, two tasks of another run held
  match(participant_of("B"));
  begin(1);
  ASSERT_EQ(ledger->plan_attempts(t0).size(), 1u);
  ledger->apply_timeouts(t0 + 89s);
  EXPECT_EQ(counters().timeouts, 0u);
  ledger->apply_timeouts(t0 + 90s);
  EXPECT_EQ(counters().timeouts, 1u);
}

// A hand-back queues the task again without failing it, and its worker gets nothing until a newer status.
TEST_F(Ledger, HandBackRequeuesAndBlocksUntilNewerStatus) {
  join("A", 2, 0, t0, 5);
  begin(1);
  const auto first = ledger->plan_attempts(t0);
  ASSERT_EQ(first.size(), 1u);
  ledger->record_result(answer(first[0], ResultKind::handed_back));
  EXPECT_EQ(counters().handed_back, 1u);
  EXPECT_EQ(counters().failed_attempts, 0u);
  EXPECT_EQ(ledger->queued_tasks(), 1u);
  EXPECT_TRUE(ledger->plan_attempts(t0).empty()) << "A still has a free slot but is blocked";
  status("A", 5, 2, 0, 2, 2, 0, t0 + 1s);  // the same status again
  EXPECT_TRUE(ledger->plan_attempts(t0 + 1s).empty());
  status("A", 6, 2, 0, 2, 2, 0, t0 + 2s);
  const auto second = ledger->plan_attempts(t0 + 2s);
  ASSERT_EQ(second.size(), 1u);
  EXPECT_EQ(second[0].attempt, 2u);
  EXPECT_EQ(counters().redispatched, 1u);

  ledger->record_result(answer(first[0], ResultKind::handed_back));
  EXPECT_EQ(counters().stale, 1u) << "a hand-back of an attempt no longer live";
  EXPECT_EQ(counters().handed_back, 1u);
}

// The first valid ok result wins; later ones, in this batch or after it, are duplicates.
TEST_F(Ledger, FirstOkResultWinsLaterOnesAreDuplicates) {
  make(cluster(600));
  join("A", 1, 0, t0);
  join("B", 1, 0, t0);
  begin(1);
  const auto first = ledger->plan_attempts(t0);
  ledger->apply_timeouts(t0 + 30s);
  const auto second = ledger->plan_attempts(t0 + 30s);
  ASSERT_EQ(first.size(), 1u);
  ASSERT_EQ(second.size(), 1u);

  ledger->record_result(answer(second[0], ResultKind::ok, 2));
  ledger->record_result(answer(first[0], ResultKind::ok, 1));
  EXPECT_EQ(counters().accepted, 1u);
  EXPECT_EQ(counters().duplicates, 1u);
  EXPECT_EQ(ledger->take_finished(), std::vector<std::size_t>{0});
  EXPECT_EQ(ledger->outcome(0).result.leader_id, 2);
  EXPECT_EQ(ledger->outcome(0).worker, second[0].worker_id);
  ledger->record_result(answer(first[0], ResultKind::error));
  EXPECT_EQ(counters().stale, 1u) << "an error for a finished task";

  const auto outcomes = ledger->end_batch();
  ASSERT_EQ(outcomes.size(), 1u);
  EXPECT_EQ(outcomes[0].result.leader_id, 2);
  ledger->record_result(answer(first[0], ResultKind::ok, 3));
  EXPECT_EQ(counters().duplicates, 2u) << "a result for a task of an earlier batch";
  EXPECT_EQ(counters().dropped_unknown, 0u);
}

// Results of another run, of unknown tasks, from a non-assignee or not written by the advertising participant are dropped.
TEST_F(Ledger, RogueResultsAreDroppedAndCounted) {
  join("A", 1, 0, t0);
  join("C", 1, 0, t0);
  begin(2);
  const auto planned = ledger->plan_attempts(t0);
  ASSERT_EQ(planned.size(), 2u);
  const PlannedAttempt& p = planned[0];
  const std::string other = p.worker_id == "A" ? "C" : "A";

  ResultReport other_run = answer(p);
  other_run.run_id = "run-2";
  ledger->record_result(other_run);
  EXPECT_EQ(counters().dropped_other_run, 1u);

  ResultReport unknown = answer(p);
  unknown.task_id = 999;
  ledger->record_result(unknown);
  EXPECT_EQ(counters().dropped_unknown, 1u);

  ledger->record_result(result(p.position, p.attempt, other));  // a real worker, but not this task's
  EXPECT_EQ(counters().dropped_unknown, 2u);

  ResultReport spoofed = answer(p);
  spoofed.participant = participant_of(other);
  ledger->record_result(spoofed);
  EXPECT_EQ(counters().dropped_unknown, 3u);

  ResultReport spoofed_error = answer(p, ResultKind::error);
  spoofed_error.participant = "P-nobody";
  ledger->record_result(spoofed_error);
  EXPECT_EQ(counters().dropped_unknown, 4u);

  EXPECT_EQ(counters().accepted, 0u);
  EXPECT_EQ(counters().failed_attempts, 0u);
  EXPECT_TRUE(ledger->take_finished().empty());
  ledger->record_result(answer(p, ResultKind::ok, 5));
  EXPECT_EQ(counters().accepted, 1u);
  EXPECT_EQ(ledger->outcome(p.position).result.leader_id, 5);
}

// Three unusable results in a row from a worker fail its attempts and ban it; spoofed ones do not count against it.
TEST_F(Ledger, ThreeMalformedInARowBanTheWorker) {
  make(cluster(600, 5));
  join("A", 4, 0, t0);
  begin(4);
  const auto planned = ledger->plan_attempts(t0);
  ASSERT_EQ(planned.size(), 4u);
  const auto bad = [](int, int) { return std::string("observations has 0 floats"); };

  for (int i = 0; i < 3; ++i) {  // spoofed: another participant under A's name
    ResultReport r = answer(planned[0]);
    r.participant = "P-spoof";
    r.problem = bad;
    ledger->record_result(r);
  }
  EXPECT_EQ(counters().dropped_malformed, 3u);
  EXPECT_EQ(counters().workers_banned, 0u);
  EXPECT_EQ(counters().failed_attempts, 0u);

  for (int i = 0; i < 2; ++i) {
    ResultReport r = answer(planned[static_cast<std::size_t>(i)]);
    r.problem = bad;
    ledger->record_result(r);
  }
  EXPECT_EQ(counters().workers_banned, 0u);
  EXPECT_EQ(counters().failed_attempts, 2u);
  EXPECT_EQ(ledger->ready_workers(), 1);
  ResultReport third = answer(planned[2]);
  third.problem = bad;
  ledger->record_result(third);
  EXPECT_EQ(counters().dropped_malformed, 6u);
  EXPECT_EQ(counters().failed_attempts, 3u);
  EXPECT_EQ(counters().workers_banned, 1u);
  EXPECT_EQ(ledger->ready_workers(), 0);
  EXPECT_NE(ledger->not_ready_reasons().find("banned"), std::string::npos);
  status("A", 2, 4, 0, 4, 4, 0, t0 + 1s);
  EXPECT_TRUE(ledger->plan_attempts(t0 + 1s).empty());
}

// A valid result in between breaks the streak: no ban.
TEST_F(Ledger, ValidResultBreaksTheMalformedStreak) {
  make(cluster(600, 5));
  join("A", 4, 0, t0);
  begin(4);
  const auto planned = ledger->plan_attempts(t0);
  ASSERT_EQ(planned.size(), 4u);
  const auto bad = [](int, int) { return std::string("bad"); };
  for (std::size_t i : {0u, 1u, 3u}) {
    if (i == 3) ledger->record_result(answer(planned[2]));
    ResultReport r = answer(planned[i]);
    r.problem = bad;
    ledger->record_result(r);
  }
  EXPECT_EQ(counters().dropped_malformed, 3u);
  EXPECT_EQ(counters().workers_banned, 0u);
  EXPECT_EQ(ledger->ready_workers(), 1);
}

// A task whose max_attempts attempts all failed is finished with status error and the last error.
TEST_F(Ledger, MaxAttemptsErrorsFailTheTaskForGood) {
  join("A", 1, 0, t0);
  begin(1);
  for (std::uint32_t n = 1; n <= 3; ++n) {
    status("A", 1 + n, 1, 0, 1, 1, 0, t0);
    const auto planned = ledger->plan_attempts(t0);
    ASSERT_EQ(planned.size(), 1u);
    EXPECT_EQ(planned[0].attempt, n);
    EXPECT_TRUE(ledger->take_finished().empty());
    ResultReport r = answer(planned[0], ResultKind::error);
    r.error = "boom " + std::to_string(n);
    ledger->record_result(r);
  }
  EXPECT_EQ(ledger->take_finished(), std::vector<std::size_t>{0});
  EXPECT_EQ(counters().failed_attempts, 3u);
  EXPECT_EQ(ledger->queued_tasks(), 0u);
  const EvalOutcome& o = ledger->outcome(0);
  EXPECT_EQ(o.result.status, FlightStatus::error);
  EXPECT_EQ(o.result.error, "failed on 3 attempt(s); last: A: boom 3");
  EXPECT_EQ(o.attempts, 3);
  status("A", 5, 1, 0, 1, 1, 0, t0);
  EXPECT_TRUE(ledger->plan_attempts(t0).empty());
}

// A worker back from a loss, or a new participant under its name, starts fresh numbering: an old block does not hold.
TEST_F(Ledger, RestartStartsFreshNumbering) {
  const std::vector<std::pair<std::string, std::string>> restarts = {
      {"back from a loss", participant_of("A")}, {"new participant", "P-A2"}};
  for (const auto& [name, participant] : restarts) {
    SCOPED_TRACE(name);
    make(cluster());
    join("A", 2, 0, t0, 10);
    begin(1);
    const auto first = ledger->plan_attempts(t0);
    ASSERT_EQ(first.size(), 1u);
    ledger->record_result(answer(first[0], ResultKind::handed_back));  // blocked until status 11
    if (participant == participant_of("A")) {
      ledger->liveliness_lost(participant);
      EXPECT_EQ(counters().workers_lost, 1u);
    }
    status("A", 1, 2, 0, 2, 2, 0, t0 + 1s, participant);
    match(participant);
    const auto again = ledger->plan_attempts(t0 + 1s);
    ASSERT_EQ(again.size(), 1u);
    EXPECT_EQ(again[0].worker_id, "A");
  }
}

// From the same live participant, a status numbered below the newest is ignored.
TEST_F(Ledger, OutOfOrderStatusIsIgnored) {
  join("A", 1, 0, t0, 5);
  begin(2);
  const auto first = ledger->plan_attempts(t0);
  ASSERT_EQ(first.size(), 1u);
  ledger->record_result(answer(first[0]));
  status("A", 7, 1, 0, 0, 0, 1, t0 + 1s);  // busy with another run's flight
  status("A", 6, 1, 0, 1, 1, 0, t0 + 2s);  // older, arriving late
  EXPECT_TRUE(ledger->plan_attempts(t0 + 2s).empty());
  status("A", 8, 1, 0, 1, 1, 0, t0 + 3s);
  EXPECT_EQ(ledger->plan_attempts(t0 + 3s).size(), 1u);
}

constexpr std::uint64_t kOurs = 0x066840eee9941db3ull;
constexpr std::uint64_t kOther = 0x166840eee9941db3ull;

// A worker whose calibration digest is not the coordinator's (or that has
// none) never gets work, however long it stays and whatever room it
// advertises; it is named once in the log and by not_ready_reasons(); the
// batch finishes on the compatible worker alone.
TEST_F(Ledger, IncompatibleWorkerIsRefused) {
  make(cluster(), kOurs);
  LogCapture log;
  digests = {{"good", kOurs}, {"odd", kOther}, {"old", 0}};
  join("odd", 4, 1, t0);
  join("old", 4, 1, t0);
  EXPECT_EQ(ledger->ready_workers(), 0);
  EXPECT_EQ(ledger->incompatible_workers(), (std::vector<std::string>{"odd", "old"}));
  EXPECT_NE(ledger->not_ready_reasons().find("'odd': incompatible (digest 166840eee9941db3 \u2260 066840eee9941db3)"),
            std::string::npos)
      << ledger->not_ready_reasons();
  begin(6);
  EXPECT_TRUE(ledger->plan_attempts(t0).empty()) << "only incompatible workers there";
  join("good", 1, 0, t0 + 1s);
  EXPECT_EQ(ledger->ready_workers(), 1);
  EXPECT_EQ(ledger->ready_slots(), 1);
  std::vector<EvalOutcome> outcomes;
  for (int step = 0; step < 6; ++step) {
    const auto now = t0 + 2s + step * 1s;
    status("odd", 2 + step, 4, 1, 4, 5, 0, now);  // heartbeats: still room for 5
    status("old", 2 + step, 4, 1, 4, 5, 0, now);
    status("good", 2 + step, 1, 0, 1, 1, 0, now);
    const auto planned = ledger->plan_attempts(now);
    ASSERT_EQ(planned.size(), 1u) << "step " << step;
    EXPECT_EQ(planned[0].worker_id, "good");
    ledger->record_result(answer(planned[0], ResultKind::ok, step));
    ledger->apply_timeouts(now);
  }
  EXPECT_EQ(ledger->take_finished().size(), 6u);
  for (const EvalOutcome& o : ledger->end_batch()) EXPECT_EQ(o.worker, "good");
  EXPECT_EQ(counters().workers_incompatible, 2u);
  EXPECT_EQ(counters().workers_lost, 0u) << "refused, not lost: they heartbeat";
  EXPECT_EQ(log.count("worker 'odd' incompatible: digest 166840eee9941db3 \u2260 coordinator's 066840eee9941db3"), 1);
  EXPECT_EQ(log.count("worker 'old' incompatible: digest 0000000000000000"), 1);
  EXPECT_EQ(log.count("advertises none"), 1);
  EXPECT_EQ(log.count("worker 'good' incompatible"), 0);
}

// A worker that turns incompatible while it holds attempts (a new digest from
// the same participant) has them dispatched again, and its late result is
// dropped; a worker back with the coordinator's digest gets work again.
TEST_F(Ledger, WorkerTurningIncompatibleHandsItsAttemptsOn) {
  make(cluster(), kOurs);
  digests = {{"A", kOurs}, {"B", kOurs}};
  join("A", 1, 0, t0);
  begin(2);
  const auto first = ledger->plan_attempts(t0);
  ASSERT_EQ(first.size(), 1u);
  EXPECT_EQ(first[0].worker_id, "A");
  digests["A"] = kOther;
  status("A", 2, 1, 0, 0, 0, 1, t0 + 1s);
  EXPECT_EQ(ledger->queued_tasks(), 2u) << "its attempt was dispatched again";
  EXPECT_EQ(counters().failed_attempts, 1u);
  ledger->record_result(answer(first[0]));  // its (differently flown) result arrives anyway
  EXPECT_EQ(counters().dropped_incompatible, 1u);
  EXPECT_TRUE(ledger->take_finished().empty());
  join("B", 2, 0, t0 + 2s);
  const auto again = ledger->plan_attempts(t0 + 2s);
  ASSERT_EQ(again.size(), 2u);
  for (const auto& p : again) EXPECT_EQ(p.worker_id, "B");
  digests["A"] = kOurs;  // restarted on the right build
  status("A", 1, 1, 0, 1, 1, 0, t0 + 3s, "P-A-new");
  match("P-A-new");
  EXPECT_EQ(ledger->ready_workers(), 2);
  EXPECT_TRUE(ledger->incompatible_workers().empty());
}

// A ledger without a digest of its own (0) checks nothing: any digest works.
TEST_F(Ledger, NoCoordinatorDigestChecksNothing) {
  digests = {{"A", kOther}, {"B", 0}};
  join("A", 1, 0, t0);
  join("B", 1, 0, t0);
  EXPECT_EQ(ledger->ready_workers(), 2);
  begin(2);
  EXPECT_EQ(ledger->plan_attempts(t0).size(), 2u);
  EXPECT_EQ(counters().workers_incompatible, 0u);
}

}  // namespace
}  // namespace privflock
