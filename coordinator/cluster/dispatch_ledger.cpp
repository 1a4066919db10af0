#include "coordinator/cluster/dispatch_ledger.hpp"

#include <algorithm>
#include <utility>

#include <spdlog/spdlog.h>

#include "worker/calibration.hpp"

namespace privflock {

namespace {

// Assumed simulation speed before any flight was measured: sim seconds per wall second.
constexpr double kAssumedRealTimeFactor = 10.0;
// Results in a row failing validation before a worker gets no more work.
constexpr int kMalformedStreakBan = 3;
// Flights measured before their speed replaces the assumed one in deadlines.
constexpr std::uint64_t kMeasuredFlightsTrusted = 3;

// Dropped results are logged, but a flood is not: the first 20 of a kind, then every 1000th.
bool worth_logging(std::uint64_t count) { return count <= 20 || count % 1000 == 0; }

double flight_sim_s(const FlightSpec& s) { return s.flight.climb_s + s.flight.random_velocity_s + s.flight.flocking_s; }

}  // namespace

DispatchLedger::DispatchLedger(std::string run_id, const ClusterConfig& cluster, ExpectedSamples expected_samples,
                               std::uint64_t calibration_digest)
    : run_id_(std::move(run_id)),
      cluster_(cluster),
      expected_samples_(std::move(expected_samples)),
      digest_(calibration_digest) {}

// ---- Workers ----

void DispatchLedger::record_status(const WorkerReport& s, Clock::time_point now) {
  Worker& w = workers_[s.worker_id];
  const bool was_alive = w.alive;
  if (!was_alive || s.participant != w.participant) {
    // Back from a loss, or a new process under the same name: its numbering
    // may restart, so a block numbered for the old one must not hold.
    w.last_sequence = 0;
    w.blocked_until_sequence = 0;
    w.sent_since_status = 0;
  }
  w.participant = s.participant;
  w.instance = s.instance;
  if (s.sequence < w.last_sequence && was_alive) return;  // out of order
  if (s.sequence != w.last_sequence) w.sent_since_status = 0;
  w.last_sequence = s.sequence;
  w.slots = s.slots;
  w.prefetch = s.prefetch;
  w.busy = s.busy;
  w.free_slots = s.free_slots;
  w.accepting = s.accepting;
  w.digest = s.calibration_digest;
  w.last_heard = now;
  if (s.stopped) {
    if (w.alive) lose_worker(s.worker_id, w, "it stopped");
    return;
  }
  w.alive = true;
  if (!was_alive)
    spdlog::info("worker '{}' on {} joined ({} slots, prefetch {})", s.worker_id, s.host, s.slots, s.prefetch);
  refuse_if_incompatible(s.worker_id, w);
}

bool DispatchLedger::incompatible(const Worker& w) const { return digest_ != 0 && w.digest != digest_; }

// An incompatible worker is named once per digest it advertises; attempts it
// held from before (possible only if its digest changed) are dispatched again.
void DispatchLedger::refuse_if_incompatible(const std::string& id, Worker& w) {
  if (!incompatible(w)) {
    w.refused_digest.reset();
    return;
  }
  if (w.in_flight > 0) requeue_attempts_on(id, w, "it turned incompatible");
  if (w.refused_digest && *w.refused_digest == w.digest) return;
  w.refused_digest = w.digest;
  ++counters_.workers_incompatible;
  spdlog::warn("worker '{}' incompatible: digest {} \u2260 coordinator's {}{}; it gets no work (it would fly "
               "differently: another CPU family or build, docs/design.md \"Determinism\")",
               id, digest_hex(w.digest), digest_hex(digest_), w.digest == 0 ? " (it advertises none: an older build)" : "");
}

void DispatchLedger::status_instance_gone(const std::string& instance) {
  for (auto& [id, w] : workers_)
    if (w.instance == instance && w.alive) lose_worker(id, w, "it left the domain");
}

void DispatchLedger::task_reader_matched(const std::string& participant) { ++task_readers_[participant]; }

void DispatchLedger::task_reader_unmatched(const std::string& participant) {
  if (--task_readers_[participant] <= 0) task_readers_.erase(participant);
}

void DispatchLedger::result_writer_matched(const std::string& participant) { ++result_writers_[participant]; }

void DispatchLedger::result_writer_unmatched(const std::string& participant) {
  if (--result_writers_[participant] > 0) return;
  result_writers_.erase(participant);
  lose_participant(participant, "its result writer is gone");
}

void DispatchLedger::status_writer_unmatched(const std::string& participant) {
  lose_participant(participant, "its status writer is gone");
}

void DispatchLedger::liveliness_lost(const std::string& participant) {
  lose_participant(participant, "its liveliness was lost");
}

void DispatchLedger::apply_timeouts(Clock::time_point now) {
  const auto lease = std::chrono::duration<double>(cluster_.lease_s);
  for (auto& [id, w] : workers_)
    if (w.alive && now - w.last_heard > lease) lose_worker(id, w, "no heartbeat within the lease");
  expire_attempts(now);
}

void DispatchLedger::lose_participant(const std::string& participant, const char* why) {
  for (auto& [id, w] : workers_)
    if (w.alive && w.participant == participant) lose_worker(id, w, why);
}

// Every live attempt on the worker fails; its tasks are queued again (or fail for good).
void DispatchLedger::lose_worker(const std::string& id, Worker& w, const std::string& why) {
  w.alive = false;
  ++counters_.workers_lost;
  const int moved = requeue_attempts_on(id, w, "was lost (" + why + ")");
  spdlog::warn("worker '{}' lost: {}; {} task(s) dispatched again", id, why, moved);
}

// Fails every live attempt on worker `id` ("worker ID WHY"), so that its
// tasks are queued again (or fail for good); returns how many.
int DispatchLedger::requeue_attempts_on(const std::string& id, Worker& w, const std::string& why) {
  int moved = 0;
  for (std::size_t i = 0; i < batch_.size(); ++i) {
    TaskState& t = batch_[i];
    if (t.done) continue;
    std::vector<std::uint32_t> on_it;
    for (const auto& [attempt, where] : t.live)
      if (where.worker == id) on_it.push_back(attempt);
    for (std::uint32_t attempt : on_it) fail_attempt(i, attempt, "worker " + id + " " + why);
    moved += static_cast<int>(on_it.size());
  }
  w.in_flight = 0;  // also forgets attempts of an abandoned batch
  return moved;
}

// ---- Attempts ----

// Ends the live attempt `attempt` of the task at `position` as failed with
// `error`, then queues the task again or fails it for good.
void DispatchLedger::fail_attempt(std::size_t position, std::uint32_t attempt, std::string error) {
  TaskState& t = batch_[position];
  t.failed.insert(attempt);
  t.last_error = std::move(error);
  ++counters_.failed_attempts;
  end_attempt(t, attempt);
  requeue_or_fail(position);
}

// After an attempt ended without an ok result: a task with no live attempt
// left is queued again, or finished with status error once max_attempts of
// its attempts failed. A task still live elsewhere, queued or done is left.
void DispatchLedger::requeue_or_fail(std::size_t position) {
  TaskState& t = batch_[position];
  if (t.done || !t.live.empty() || t.queued) return;
  if (static_cast<int>(t.failed.size()) >= cluster_.max_attempts) {
    t.done = true;
    t.outcome.task_id = t.task->task_id;
    t.outcome.result = FlightResult{};
    t.outcome.result.status = FlightStatus::error;
    t.outcome.result.error = "failed on " + std::to_string(t.failed.size()) + " attempt(s); last: " + t.last_error;
    t.outcome.attempts = static_cast<int>(t.attempts_made);
    spdlog::error("task {}/{} failed for good: {}", run_id_, t.task->task_id, t.outcome.result.error);
    finished_.push_back(position);
    return;
  }
  t.queued = true;
  queue_.push_back(position);
}

// Forgets a live attempt (no-op when it is not live) and frees its place on its worker.
void DispatchLedger::end_attempt(TaskState& t, std::uint32_t attempt) {
  auto it = t.live.find(attempt);
  if (it == t.live.end()) return;
  if (auto w = workers_.find(it->second.worker); w != workers_.end() && w->second.in_flight > 0)
    --w->second.in_flight;
  t.live.erase(it);
}

void DispatchLedger::expire_attempts(Clock::time_point now) {
  for (std::size_t i = 0; i < batch_.size(); ++i) {
    TaskState& t = batch_[i];
    if (t.done) continue;
    std::vector<std::uint32_t> expired;
    for (const auto& [attempt, where] : t.live)
      if (now >= where.deadline) expired.push_back(attempt);
    for (std::uint32_t attempt : expired) {
      const Attempt where = t.live.at(attempt);
      ++counters_.timeouts;
      spdlog::warn("task {}/{} attempt {} on '{}' missed its deadline", run_id_, t.task->task_id, attempt,
                   where.worker);
      fail_attempt(i, attempt, "no result from " + where.worker + " within " + std::to_string(where.allowed_s) + " s");
    }
  }
}

bool DispatchLedger::is_ready(const Worker& w) const {
  return w.alive && !w.banned && !incompatible(w) && task_readers_.count(w.participant) &&
         result_writers_.count(w.participant);
}

// Attempts `w` takes now: what it advertised (free slots plus free queue
// places) less what was made since, and never more than slots + prefetch of
// this run's attempts on it. 0 while it is not ready or blocked after a hand-back.
int DispatchLedger::room(const Worker& w) const {
  if (!is_ready(w) || w.last_sequence < w.blocked_until_sequence) return 0;
  const int accepts = static_cast<int>(std::max(w.free_slots, w.accepting));
  const int advertised = accepts - static_cast<int>(w.sent_since_status);
  const int own_limit = static_cast<int>(w.slots + w.prefetch) - w.in_flight;
  return std::max(0, std::min(advertised, own_limit));
}

// The part of room() that starts running at once (free slots, not queue places).
int DispatchLedger::slot_room(const Worker& w) const {
  const int free_now = std::min(static_cast<int>(w.free_slots) - static_cast<int>(w.sent_since_status),
                                static_cast<int>(w.slots) - w.in_flight);
  return std::max(0, std::min(room(w), free_now));
}

// Deadline of one flight of `t`: its expected wall time (from the measured
// speed once trusted) times the factor, at least the minimum.
double DispatchLedger::deadline_s(const TaskState& t) const {
  const double s_per_sim_s =
      measured_count_ >= kMeasuredFlightsTrusted ? measured_s_per_sim_s_ : 1.0 / kAssumedRealTimeFactor;
  return std::max(cluster_.task_timeout_min_s, cluster_.task_timeout_factor * t.sim_s * s_per_sim_s);
}

// Deadline of an attempt made now on `w`. A queued attempt starts only after
// the flights ahead of it: with `ahead` tasks held there (as far as known) it
// may wait ahead / slots flights, so it gets one more deadline_s per such wait.
double DispatchLedger::attempt_deadline_s(const TaskState& t, const Worker& w) const {
  const int ahead = std::max(w.in_flight, static_cast<int>(w.busy + w.sent_since_status));
  const int waits = ahead / static_cast<int>(std::max(1u, w.slots));
  return deadline_s(t) * (1 + waits);
}

// ---- The batch ----

void DispatchLedger::begin_batch(std::span<const EvalTask> tasks) {
  batch_.assign(tasks.size(), {});
  index_.clear();
  queue_.clear();
  finished_.clear();
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    TaskState& t = batch_[i];
    t.task = &tasks[i];
    t.expected_robots = tasks[i].spec.flight.robots;
    t.expected_samples = expected_samples_ ? expected_samples_(tasks[i].spec) : -1;
    t.sim_s = flight_sim_s(tasks[i].spec);
    t.queued = true;
    index_[tasks[i].task_id] = i;
    queue_.push_back(i);
  }
}

std::vector<PlannedAttempt> DispatchLedger::plan_attempts(Clock::time_point now) {
  std::vector<PlannedAttempt> out;
  if (queue_.empty()) return out;
  std::vector<std::string> ids;
  for (auto& [id, w] : workers_)
    if (room(w) > 0) ids.push_back(id);
  if (ids.empty()) return out;
  std::rotate(ids.begin(), ids.begin() + static_cast<long>(round_robin_ % ids.size()), ids.end());
  ++round_robin_;
  const auto tail = static_cast<std::size_t>(ready_workers());
  // Free slots first, so an idle worker is never left idle while another
  // queues. The last tasks (fewer than the ready workers) are not queued
  // ahead: they go to whichever worker frees a slot first, as with a shared
  // in-process queue, rather than wait behind a flight on a slower worker.
  deal(ids, false, 0, now, out);
  deal(ids, true, tail, now, out);
  return out;
}

// Rounds over `ids`, one queued task to each worker with room of the kind
// (queue places included or free slots only) per round, until a round gives
// nothing or fewer than `min_queued` tasks (or none) are left queued.
void DispatchLedger::deal(const std::vector<std::string>& ids, bool queue_places, std::size_t min_queued,
                          Clock::time_point now, std::vector<PlannedAttempt>& out) {
  bool any = true;
  while (any && !queue_.empty()) {
    any = false;
    for (const auto& id : ids) {
      if (queue_.empty() || queue_.size() < min_queued) return;
      Worker& w = workers_[id];
      if ((queue_places ? room(w) : slot_room(w)) <= 0) continue;
      out.push_back(make_attempt(id, w, now));
      any = true;
    }
  }
}

// Makes the next queued task an attempt on worker `id`, live from `now`.
PlannedAttempt DispatchLedger::make_attempt(const std::string& id, Worker& w, Clock::time_point now) {
  const std::size_t i = queue_.front();
  queue_.pop_front();
  TaskState& t = batch_[i];
  t.queued = false;
  const std::uint32_t attempt = ++t.attempts_made;
  if (attempt > 1) ++counters_.redispatched;
  ++counters_.dispatched;
  const double allowed_s = attempt_deadline_s(t, w);
  t.live[attempt] = Attempt{
      id, now + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(allowed_s)), allowed_s};
  t.sent_to.insert(id);
  ++w.in_flight;
  ++w.sent_since_status;
  return PlannedAttempt{i, id, attempt};
}

std::vector<std::size_t> DispatchLedger::take_finished() {
  std::vector<std::size_t> out;
  out.swap(finished_);
  return out;
}

const EvalOutcome& DispatchLedger::outcome(std::size_t position) const { return batch_.at(position).outcome; }

std::vector<EvalOutcome> DispatchLedger::end_batch() {
  std::vector<EvalOutcome> outcomes;
  outcomes.reserve(batch_.size());
  for (auto& t : batch_) {
    completed_.insert(t.task->task_id);
    outcomes.push_back(std::move(t.outcome));
  }
  batch_.clear();
  index_.clear();
  return outcomes;
}

void DispatchLedger::abandon_batch() {
  batch_.clear();
  index_.clear();
  queue_.clear();
  finished_.clear();
}

// ---- Results ----

void DispatchLedger::record_result(const ResultReport& r) {
  if (r.run_id != run_id_) {
    ++counters_.dropped_other_run;
    return;
  }
  const auto found = index_.find(r.task_id);
  if (found == index_.end()) {
    drop_unknown_task(r);
    return;
  }
  const std::size_t i = found->second;
  TaskState& t = batch_[i];
  Worker* worker = advertiser(r.worker_id, r.participant);
  const std::string problem = r.problem ? r.problem(t.expected_robots, t.expected_samples) : std::string();
  if (!problem.empty()) {
    drop_malformed(i, r, worker, problem);
    return;
  }
  if (t.done) {
    if (r.kind == ResultKind::ok)
      ++counters_.duplicates;
    else
      ++counters_.stale;
    end_attempt(t, r.attempt);
    return;
  }
  if (worker && incompatible(*worker)) {
    if (worth_logging(++counters_.dropped_incompatible))
      spdlog::warn("dropped a result for task {}/{} from '{}', whose calibration digest is not the coordinator's "
                   "({} so far)",
                   run_id_, r.task_id, r.worker_id, counters_.dropped_incompatible);
    return;
  }
  if (!worker || !t.sent_to.count(r.worker_id)) {
    if (worth_logging(++counters_.dropped_unknown))
      spdlog::warn("dropped a result for task {}/{} from '{}', which it was not sent to{} ({} so far)", run_id_,
                   r.task_id, r.worker_id, worker ? "" : " (or not written by that worker)",
                   counters_.dropped_unknown);
    return;
  }
  switch (r.kind) {
    case ResultKind::handed_back:
      take_hand_back(i, r, *worker);
      return;
    case ResultKind::error:
      worker->malformed_streak = 0;
      take_error(i, r);
      return;
    case ResultKind::ok:
      worker->malformed_streak = 0;
      accept(i, r);
      return;
  }
}

// The worker `worker_id` if `participant` is the one advertising it, else null.
DispatchLedger::Worker* DispatchLedger::advertiser(const std::string& worker_id, const std::string& participant) {
  auto it = workers_.find(worker_id);
  return it != workers_.end() && it->second.participant == participant ? &it->second : nullptr;
}

// A result of this run for a task not in the batch: a duplicate of an earlier
// batch's, or unknown.
void DispatchLedger::drop_unknown_task(const ResultReport& r) {
  if (completed_.count(r.task_id)) {
    ++counters_.duplicates;
    return;
  }
  if (worth_logging(++counters_.dropped_unknown))
    spdlog::warn("dropped a result for unknown task {}/{} from '{}' ({} so far)", run_id_, r.task_id, r.worker_id,
                 counters_.dropped_unknown);
}

// An unusable result: counted against the worker that really sent it (banned
// at the streak limit) and, when it answers that worker's live attempt, that
// attempt fails.
void DispatchLedger::drop_malformed(std::size_t position, const ResultReport& r, Worker* worker,
                                    const std::string& problem) {
  if (worth_logging(++counters_.dropped_malformed))
    spdlog::warn("dropped a malformed result for task {}/{} attempt {} from '{}': {} ({} so far)", run_id_,
                 r.task_id, r.attempt, r.worker_id, problem, counters_.dropped_malformed);
  if (!worker) return;
  if (++worker->malformed_streak >= kMalformedStreakBan && !worker->banned) {
    worker->banned = true;
    ++counters_.workers_banned;
    spdlog::error("worker '{}' sent {} malformed results in a row: it gets no more work", r.worker_id,
                  worker->malformed_streak);
  }
  const TaskState& t = batch_[position];
  const auto live = t.live.find(r.attempt);
  if (!t.done && live != t.live.end() && live->second.worker == r.worker_id)
    fail_attempt(position, r.attempt, "malformed result from " + r.worker_id + ": " + problem);
}

// A hand-back of a live attempt: the task is queued again (not a failure) and
// the worker gets nothing until it publishes a newer status.
void DispatchLedger::take_hand_back(std::size_t position, const ResultReport& r, Worker& worker) {
  TaskState& t = batch_[position];
  const auto live = t.live.find(r.attempt);
  if (live == t.live.end() || live->second.worker != r.worker_id) {
    ++counters_.stale;
    return;
  }
  ++counters_.handed_back;
  worker.blocked_until_sequence = worker.last_sequence + 1;
  end_attempt(t, r.attempt);
  requeue_or_fail(position);
}

// An error result of a live attempt fails it.
void DispatchLedger::take_error(std::size_t position, const ResultReport& r) {
  const TaskState& t = batch_[position];
  const auto live = t.live.find(r.attempt);
  if (live == t.live.end() || live->second.worker != r.worker_id) {
    ++counters_.stale;
    return;
  }
  spdlog::warn("task {}/{} attempt {} failed on '{}': {}", run_id_, r.task_id, r.attempt, r.worker_id, r.error);
  fail_attempt(position, r.attempt, r.worker_id + ": " + r.error);
}

// The first usable ok result from an assignee finishes the task, whichever
// attempt it answers; its other attempts end, and its speed feeds the deadlines.
void DispatchLedger::accept(std::size_t position, const ResultReport& r) {
  TaskState& t = batch_[position];
  t.done = true;
  t.outcome.task_id = t.task->task_id;
  t.outcome.result = r.content ? r.content() : FlightResult{};
  t.outcome.worker = r.worker_id;
  t.outcome.attempts = static_cast<int>(t.attempts_made);
  while (!t.live.empty()) end_attempt(t, t.live.begin()->first);
  if (t.queued) {
    queue_.erase(std::remove(queue_.begin(), queue_.end(), position), queue_.end());
    t.queued = false;
  }
  ++counters_.accepted;
  const double wall_s = t.outcome.result.wall_time_s;
  if (wall_s > 0 && t.sim_s > 0) {
    const double s_per_sim_s = wall_s / t.sim_s;
    measured_s_per_sim_s_ = measured_count_ == 0 ? s_per_sim_s : 0.8 * measured_s_per_sim_s_ + 0.2 * s_per_sim_s;
    ++measured_count_;
  }
  finished_.push_back(position);
}

// ---- Queries ----

int DispatchLedger::ready_workers() const {
  int n = 0;
  for (const auto& [id, w] : workers_) n += is_ready(w) ? 1 : 0;
  return n;
}

std::vector<std::string> DispatchLedger::incompatible_workers() const {
  std::vector<std::string> out;
  for (const auto& [id, w] : workers_)
    if (w.alive && incompatible(w)) out.push_back(id);
  return out;
}

std::uint32_t DispatchLedger::tasks_held_by(const std::string& worker_id) const {
  const auto it = workers_.find(worker_id);
  return it == workers_.end() ? 0 : it->second.busy;
}

int DispatchLedger::ready_slots() const {
  int slots = 0;
  for (const auto& [id, w] : workers_)
    if (is_ready(w)) slots += static_cast<int>(w.slots);
  return slots;
}

std::size_t DispatchLedger::queued_tasks() const { return queue_.size(); }

std::string DispatchLedger::not_ready_reasons() const {
  std::string out;
  for (const auto& [id, w] : workers_) {
    if (is_ready(w) || !w.alive) continue;
    out += " '" + id + "':" + (w.banned ? " banned" : "") +
           (incompatible(w) ? " incompatible (digest " + digest_hex(w.digest) + " \u2260 " + digest_hex(digest_) + ")"
                            : "") +
           (task_readers_.count(w.participant) ? "" : " task reader unmatched") +
           (result_writers_.count(w.participant) ? "" : " result writer unmatched") + ";";
  }
  return out;
}

bool DispatchLedger::heard_from(const std::string& participant) const {
  for (const auto& entry : workers_)
    if (entry.second.participant == participant) return true;
  return false;
}

}  // namespace privflock
