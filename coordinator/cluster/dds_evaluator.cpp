#include "coordinator/cluster/dds_evaluator.hpp"

#include <algorithm>
#include <atomic>
#include <deque>
#include <condition_variable>
#include <map>
#include <mutex>
#include <set>
#include <unordered_map>
#include <utility>

#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <privflock_idl/flight.h>
#include <privflock_idl/status.h>
#include <spdlog/spdlog.h>

#include "common/wire.hpp"

namespace privflock {

namespace fdds = eprosima::fastdds::dds;
using Clock = std::chrono::steady_clock;

namespace {

// Assumed simulation speed before any flight was measured: sim seconds per wall second.
constexpr double kAssumedRealTimeFactor = 10.0;
// Results in a row failing validation before a worker gets no more work.
constexpr int kMalformedStreakBan = 3;

// The participant part (GUID prefix) of an entity's instance handle.
std::string participant_key(const fdds::InstanceHandle_t& handle) {
  const auto guid = eprosima::fastrtps::rtps::iHandle2GUID(handle);
  return std::string(reinterpret_cast<const char*>(guid.guidPrefix.value), 12);
}

// Dropped results are logged, but a flood is not: the first 20 of a kind, then every 1000th.
bool worth_logging(std::uint64_t count) { return count <= 20 || count % 1000 == 0; }

double flight_sim_s(const FlightSpec& s) { return s.flight.climb_s + s.flight.random_velocity_s + s.flight.flocking_s; }

}  // namespace

struct DdsEvaluator::Impl : public fdds::DataReaderListener, public fdds::DataWriterListener {
  struct Worker {
    std::string participant;          // GUID prefix of its participant ("" until known)
    fdds::InstanceHandle_t instance;  // its WorkerStatus instance
    std::uint64_t last_sequence = 0;  // of the newest WorkerStatus
    std::uint32_t slots = 0;
    std::uint32_t prefetch = 0;       // tasks it queues beyond its slots
    std::uint32_t busy = 0;           // tasks it held (running + queued), all runs
    std::uint32_t free_slots = 0;     // as advertised in the newest WorkerStatus
    std::uint32_t accepting = 0;      // tasks it takes (free slots + free queue places), same status
    std::uint32_t sent_since_status = 0;  // attempts sent after that status arrived
    std::uint64_t blocked_until_sequence = 0;  // after a hand-back: wait for a newer status
    int in_flight = 0;                // live attempts of this run on it
    int malformed_streak = 0;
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
    idl::FlightSpec wire_spec;
    int expected_robots = 0;
    int expected_samples = -1;
    double sim_s = 0;
    bool done = false;
    bool queued = false;
    std::uint32_t attempts_sent = 0;
    std::map<std::uint32_t, Attempt> live;  // attempt number -> where
    std::set<std::uint32_t> failed;         // attempt numbers that failed
    std::set<std::string> sent_to;          // workers any attempt went to
    std::string last_error;
    EvalOutcome outcome;
  };

  struct Send {
    idl::FlightTask task;
  };

  Impl(const dds::ParticipantSettings& settings, std::string run, const ClusterConfig& c, ExpectedSamples expected)
      : run_id(std::move(run)), cluster(c), expected_samples(std::move(expected)), participant(settings) {
    if (run_id.find('\'') != std::string::npos) throw std::invalid_argument("run id must not contain a quote");
    auto& pub = participant.publisher();
    auto& sub = participant.subscriber();
    tasks_writer = pub.create_datawriter(&participant.tasks_topic(), dds::writer_qos(dds::TopicKind::tasks, pub),
                                         static_cast<fdds::DataWriterListener*>(this),
                                         fdds::StatusMask::publication_matched());
    results_reader = sub.create_datareader(&participant.results_topic(),
                                           dds::reader_qos(dds::TopicKind::results, sub),
                                           static_cast<fdds::DataReaderListener*>(this),
                                           fdds::StatusMask::data_available() << fdds::StatusMask::subscription_matched());
    status_reader = sub.create_datareader(&participant.workers_topic(), dds::reader_qos(dds::TopicKind::workers, sub),
                                          static_cast<fdds::DataReaderListener*>(this),
                                          fdds::StatusMask::data_available() << fdds::StatusMask::subscription_matched()
                                                                            << fdds::StatusMask::liveliness_changed());
    if (!tasks_writer || !results_reader || !status_reader)
      throw std::runtime_error("cannot create the DDS evaluator's readers/writers");
    spdlog::info("DDS evaluator for run '{}' on domain {} (lease {} s, deadline >= {} s, {} attempts)", run_id,
                 participant.domain(), cluster.lease_s, cluster.task_timeout_min_s, cluster.max_attempts);
  }

  // Deletes the entities that call back into this object before its state goes.
  ~Impl() override {
    if (results_reader) participant.subscriber().delete_datareader(results_reader);
    if (status_reader) participant.subscriber().delete_datareader(status_reader);
    if (tasks_writer) participant.publisher().delete_datawriter(tasks_writer);
  }

  // ---- Fast DDS listener threads: touch only state guarded by mutex ----

  void on_data_available(fdds::DataReader* reader) override {
    if (reader == status_reader)
      take_statuses();
    else if (reader == results_reader)
      take_results();
  }

  // Matched endpoints are counted per remote participant (GUID prefix); a worker
  // is ready once its task reader and its result writer are matched here.
  // (get_matched_publications / get_matched_subscriptions are unsupported in 2.9.1.)
  void on_subscription_matched(fdds::DataReader* reader, const fdds::SubscriptionMatchedStatus& s) override {
    const std::string key = participant_key(s.last_publication_handle);
    std::lock_guard lock(mutex);
    if (s.current_count_change != 1 && s.current_count_change != -1)
      spdlog::warn("subscription matched change of {} at once", s.current_count_change);
    if (reader == results_reader) {
      if (s.current_count_change > 0) ++result_writers[key];
      if (s.current_count_change < 0 && --result_writers[key] <= 0) {
        result_writers.erase(key);
        lose_participant(key, "its result writer is gone");
      }
    } else if (reader == status_reader && s.current_count_change < 0) {
      lose_participant(key, "its status writer is gone");
    }
    cv.notify_all();
  }

  void on_liveliness_changed(fdds::DataReader* reader, const fdds::LivelinessChangedStatus& s) override {
    if (reader != status_reader || s.not_alive_count_change <= 0) return;
    std::lock_guard lock(mutex);
    lose_participant(participant_key(s.last_publication_handle), "its liveliness was lost");
    cv.notify_all();
  }

  void on_publication_matched(fdds::DataWriter*, const fdds::PublicationMatchedStatus& s) override {
    const std::string key = participant_key(s.last_subscription_handle);
    std::lock_guard lock(mutex);
    if (s.current_count_change != 1 && s.current_count_change != -1)
      spdlog::warn("publication matched change of {} at once", s.current_count_change);
    if (s.current_count_change > 0) ++task_readers[key];
    if (s.current_count_change < 0 && --task_readers[key] <= 0) task_readers.erase(key);
    cv.notify_all();
  }

  void take_statuses() {
    idl::WorkerStatus st;
    fdds::SampleInfo info;
    while (dds::ok(status_reader->take_next_sample(&st, &info))) {
      std::lock_guard lock(mutex);
      if (!info.valid_data) {  // disposed or unregistered: the worker left
        for (auto& [id, w] : workers)
          if (w.instance == info.instance_handle && w.alive) lose_worker(id, w, "it left the domain");
        continue;
      }
      auto& w = workers[st.worker_id()];
      const bool was_alive = w.alive;
      const std::string participant = participant_key(info.publication_handle);
      if (!was_alive || participant != w.participant) {
        // A worker back from a loss, or a new process under the same name: its
        // numbering may restart (a block after a hand-back, numbered for the old
        // process, would otherwise hold until the new one counted that far).
        w.last_sequence = 0;
        w.blocked_until_sequence = 0;
        w.sent_since_status = 0;
      }
      w.participant = participant;
      w.instance = info.instance_handle;
      if (st.sequence_number() < w.last_sequence && was_alive) continue;  // out of order
      if (st.sequence_number() != w.last_sequence) w.sent_since_status = 0;
      w.last_sequence = st.sequence_number();
      w.slots = st.slots();
      w.prefetch = st.prefetch();
      w.busy = st.busy();
      w.free_slots = st.free_slots();
      w.accepting = st.accepting();
      w.last_heard = Clock::now();
      if (st.state() == idl::WORKER_STOPPED) {
        if (w.alive) lose_worker(st.worker_id(), w, "it stopped");
        continue;
      }
      w.alive = true;
      if (!was_alive)
        spdlog::info("worker '{}' on {} joined ({} slots, prefetch {})", st.worker_id(), st.host(), st.slots(),
                     st.prefetch());
    }
    cv.notify_all();
  }

  void take_results() {
    idl::FlightResult r;
    fdds::SampleInfo info;
    while (dds::ok(results_reader->take_next_sample(&r, &info))) {
      if (!info.valid_data) continue;
      std::lock_guard lock(mutex);
      on_result(r, participant_key(info.publication_handle));
    }
    cv.notify_all();
  }

  // ---- State transitions; callers hold mutex ----

  void lose_participant(const std::string& key, const char* why) {
    for (auto& [id, w] : workers)
      if (w.alive && w.participant == key) lose_worker(id, w, why);
  }

  void lose_worker(const std::string& id, Worker& w, const std::string& why) {
    w.alive = false;
    ++counters.workers_lost;
    int moved = 0;
    for (std::size_t i = 0; i < batch.size(); ++i) {
      TaskState& t = batch[i];
      if (t.done) continue;
      for (auto it = t.live.begin(); it != t.live.end();) {
        if (it->second.worker != id) {
          ++it;
          continue;
        }
        t.failed.insert(it->first);
        t.last_error = "worker " + id + " was lost (" + why + ")";
        it = t.live.erase(it);
        ++counters.failed_attempts;
        ++moved;
      }
      settle(i);
    }
    w.in_flight = 0;
    spdlog::warn("worker '{}' lost: {}; {} task(s) dispatched again", id, why, moved);
  }

  // After an attempt ended without an ok result: finish the task as failed, or queue it again.
  void settle(std::size_t i) {
    TaskState& t = batch[i];
    if (t.done || !t.live.empty() || t.queued) return;
    if (static_cast<int>(t.failed.size()) >= cluster.max_attempts) {
      t.done = true;
      t.outcome.task_id = t.task->task_id;
      t.outcome.result = FlightResult{};
      t.outcome.result.status = FlightStatus::error;
      t.outcome.result.error =
          "failed on " + std::to_string(t.failed.size()) + " attempt(s); last: " + t.last_error;
      t.outcome.attempts = static_cast<int>(t.attempts_sent);
      spdlog::error("task {}/{} failed for good: {}", run_id, t.task->task_id, t.outcome.result.error);
      finished.push_back(i);
      return;
    }
    t.queued = true;
    ready.push_back(i);
  }

  void end_attempt(TaskState& t, std::uint32_t attempt) {
    auto it = t.live.find(attempt);
    if (it == t.live.end()) return;
    if (auto w = workers.find(it->second.worker); w != workers.end() && w->second.in_flight > 0)
      --w->second.in_flight;
    t.live.erase(it);
  }

  // `sender` is the GUID prefix of the participant that wrote the result: only
  // a result from the participant that advertised worker_id counts for it.
  void on_result(const idl::FlightResult& r, const std::string& sender) {
    if (r.run_id() != run_id) {
      ++counters.dropped_other_run;
      return;
    }
    auto found = index.find(r.task_id());
    if (found == index.end()) {
      if (completed.count(r.task_id())) {
        ++counters.duplicates;
      } else {
        if (worth_logging(++counters.dropped_unknown))
          spdlog::warn("dropped a result for unknown task {}/{} from '{}' ({} so far)", run_id, r.task_id(),
                       r.worker_id(), counters.dropped_unknown);
      }
      return;
    }
    const std::size_t i = found->second;
    TaskState& t = batch[i];
    auto worker = workers.find(r.worker_id());
    if (worker != workers.end() && worker->second.participant != sender) worker = workers.end();
    const bool authentic = worker != workers.end();
    const std::string problem = result_problem(r, t.expected_robots, t.expected_samples);
    if (!problem.empty()) {
      if (worth_logging(++counters.dropped_malformed))
        spdlog::warn("dropped a malformed result for task {}/{} attempt {} from '{}': {} ({} so far)", run_id,
                     r.task_id(), r.attempt(), r.worker_id(), problem, counters.dropped_malformed);
      if (worker != workers.end() && ++worker->second.malformed_streak >= kMalformedStreakBan &&
          !worker->second.banned) {
        worker->second.banned = true;
        ++counters.workers_banned;
        spdlog::error("worker '{}' sent {} malformed results in a row: it gets no more work", r.worker_id(),
                      worker->second.malformed_streak);
      }
      const auto live_it = t.live.find(r.attempt());
      if (authentic && !t.done && live_it != t.live.end() && live_it->second.worker == r.worker_id()) {
        t.failed.insert(r.attempt());
        t.last_error = "malformed result from " + r.worker_id() + ": " + problem;
        ++counters.failed_attempts;
        end_attempt(t, r.attempt());
        settle(i);
      }
      return;
    }
    if (t.done) {
      if (r.status() == idl::RESULT_OK) ++counters.duplicates; else ++counters.stale;
      end_attempt(t, r.attempt());
      return;
    }
    if (!authentic || !t.sent_to.count(r.worker_id())) {
      if (worth_logging(++counters.dropped_unknown))
        spdlog::warn("dropped a result for task {}/{} from '{}', which it was not sent to{} ({} so far)", run_id,
                     r.task_id(), r.worker_id(), authentic ? "" : " (or not written by that worker)",
                     counters.dropped_unknown);
      return;
    }
    auto live = t.live.find(r.attempt());
    const bool is_live = live != t.live.end() && live->second.worker == r.worker_id();
    if (r.status() == idl::RESULT_HANDED_BACK) {
      if (!is_live) {
        ++counters.stale;
        return;
      }
      ++counters.handed_back;
      if (worker != workers.end()) worker->second.blocked_until_sequence = worker->second.last_sequence + 1;
      end_attempt(t, r.attempt());
      settle(i);
      return;
    }
    if (worker != workers.end()) worker->second.malformed_streak = 0;
    if (r.status() == idl::RESULT_ERROR) {
      if (!is_live) {
        ++counters.stale;
        return;
      }
      t.failed.insert(r.attempt());
      t.last_error = r.worker_id() + ": " + r.error();
      ++counters.failed_attempts;
      spdlog::warn("task {}/{} attempt {} failed on '{}': {}", run_id, r.task_id(), r.attempt(), r.worker_id(),
                   r.error());
      end_attempt(t, r.attempt());
      settle(i);
      return;
    }
    // The first valid ok result wins.
    t.done = true;
    t.outcome.task_id = t.task->task_id;
    t.outcome.result = from_idl(r);
    t.outcome.worker = r.worker_id();
    t.outcome.attempts = static_cast<int>(t.attempts_sent);
    while (!t.live.empty()) end_attempt(t, t.live.begin()->first);
    if (t.queued) ready.erase(std::remove(ready.begin(), ready.end(), i), ready.end()), t.queued = false;
    ++counters.accepted;
    if (r.wall_time_s() > 0 && t.sim_s > 0) {
      const double s_per_sim_s = r.wall_time_s() / t.sim_s;
      measured_s_per_sim_s = measured_count == 0 ? s_per_sim_s : 0.8 * measured_s_per_sim_s + 0.2 * s_per_sim_s;
      ++measured_count;
    }
    finished.push_back(i);
  }

  bool worker_ready(const Worker& w) const {
    return w.alive && !w.banned && task_readers.count(w.participant) && result_writers.count(w.participant);
  }

  // Attempts `w` takes now: what it advertised (free slots plus free queue
  // places) less what was sent since, and never more than slots + prefetch of
  // this run's attempts on it.
  int credit(const Worker& w) const {
    if (!worker_ready(w) || w.last_sequence < w.blocked_until_sequence) return 0;
    const int accepts = static_cast<int>(std::max(w.free_slots, w.accepting));  // accepting 0: an older publisher
    const int advertised = accepts - static_cast<int>(w.sent_since_status);
    const int own_limit = static_cast<int>(w.slots + w.prefetch) - w.in_flight;
    return std::max(0, std::min(advertised, own_limit));
  }

  // The part of credit() that starts running at once (free slots, not queue places).
  int run_credit(const Worker& w) const {
    const int free_now = std::min(static_cast<int>(w.free_slots) - static_cast<int>(w.sent_since_status),
                                  static_cast<int>(w.slots) - w.in_flight);
    return std::max(0, std::min(credit(w), free_now));
  }

  double deadline_s(const TaskState& t) const {
    const double s_per_sim_s = measured_count >= 3 ? measured_s_per_sim_s : 1.0 / kAssumedRealTimeFactor;
    return std::max(cluster.task_timeout_min_s, cluster.task_timeout_factor * t.sim_s * s_per_sim_s);
  }

  // Deadline of an attempt sent now to `w`. A queued attempt starts only after
  // the flights ahead of it: with `ahead` tasks held there (as far as known) it
  // may wait ahead / slots flights, so it gets one more deadline_s per such wait.
  double attempt_deadline_s(const TaskState& t, const Worker& w) const {
    const int ahead = std::max(w.in_flight, static_cast<int>(w.busy + w.sent_since_status));
    const int waits = ahead / static_cast<int>(std::max(1u, w.slots));
    return deadline_s(t) * (1 + waits);
  }

  // Heartbeat timeouts and attempt deadlines.
  void check_time(Clock::time_point now) {
    const auto lease = std::chrono::duration<double>(cluster.lease_s);
    for (auto& [id, w] : workers)
      if (w.alive && now - w.last_heard > lease) lose_worker(id, w, "no heartbeat within the lease");
    for (std::size_t i = 0; i < batch.size(); ++i) {
      TaskState& t = batch[i];
      if (t.done) continue;
      bool changed = false;
      for (auto it = t.live.begin(); it != t.live.end();) {
        if (now < it->second.deadline) {
          ++it;
          continue;
        }
        ++counters.timeouts;
        ++counters.failed_attempts;
        t.failed.insert(it->first);
        t.last_error = "no result from " + it->second.worker + " within " + std::to_string(it->second.allowed_s) + " s";
        spdlog::warn("task {}/{} attempt {} on '{}' missed its deadline", run_id, t.task->task_id, it->first,
                     it->second.worker);
        auto next = std::next(it);
        end_attempt(t, it->first);
        it = next;
        changed = true;
      }
      if (changed) settle(i);
    }
  }

  // Picks attempts to send, round-robin over workers with credit, one task per
  // worker per round: first into free slots (so an idle worker is never left
  // idle while another queues), then into queue places (prefetch). The last
  // tasks of a batch (fewer than there are workers) are not queued ahead: they
  // go to whichever worker frees a slot first, as with a shared in-process
  // queue, rather than waiting behind a flight on a worker that turned out slower.
  std::vector<Send> plan(Clock::time_point now) {
    std::vector<Send> sends;
    if (ready.empty()) return sends;
    std::vector<std::string> ids;
    for (auto& [id, w] : workers)
      if (credit(w) > 0) ids.push_back(id);
    if (ids.empty()) return sends;
    std::rotate(ids.begin(), ids.begin() + static_cast<long>(round_robin % ids.size()), ids.end());
    ++round_robin;
    const std::size_t tail = static_cast<std::size_t>(ready_count());
    for (int pass = 0; pass < 2 && !ready.empty(); ++pass) {
      bool any = true;
      while (any && !ready.empty()) {
        any = false;
        for (const auto& id : ids) {
          if (ready.empty() || (pass == 1 && ready.size() < tail)) break;
          Worker& w = workers[id];
          if ((pass == 0 ? run_credit(w) : credit(w)) <= 0) continue;
          sends.push_back(send(id, w, now));
          any = true;
        }
      }
    }
    return sends;
  }

  // Makes the next ready task an attempt on worker `id`.
  Send send(const std::string& id, Worker& w, Clock::time_point now) {
    const std::size_t i = ready.front();
    ready.pop_front();
    TaskState& t = batch[i];
    t.queued = false;
    const std::uint32_t attempt = ++t.attempts_sent;
    if (attempt > 1) ++counters.redispatched;
    ++counters.dispatched;
    const double allowed_s = attempt_deadline_s(t, w);
    t.live[attempt] = Attempt{
        id, now + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(allowed_s)), allowed_s};
    t.sent_to.insert(id);
    ++w.in_flight;
    ++w.sent_since_status;
    idl::FlightTask task;
    task.run_id(run_id);
    task.task_id(t.task->task_id);
    task.worker_id(id);
    task.attempt(attempt);
    task.generation(static_cast<std::uint32_t>(t.task->generation));
    task.index(static_cast<std::uint32_t>(t.task->index));
    task.spec(t.wire_spec);
    return Send{std::move(task)};
  }

  // Why seen workers are not ready, for the waiting log ("" when none).
  std::string not_ready_reasons() const {
    std::string out;
    for (auto& [id, w] : workers) {
      if (worker_ready(w) || !w.alive) continue;
      out += " '" + id + "':" + (w.banned ? " banned" : "") + (task_readers.count(w.participant) ? "" : " task reader unmatched") +
             (result_writers.count(w.participant) ? "" : " result writer unmatched") + ";";
    }
    return out;
  }

  int ready_count() const {
    int n = 0;
    for (auto& [id, w] : workers) n += worker_ready(w) ? 1 : 0;
    return n;
  }

  // Constant after construction.
  const std::string run_id;
  const ClusterConfig cluster;
  const ExpectedSamples expected_samples;
  dds::Participant participant;
  fdds::DataWriter* tasks_writer = nullptr;
  fdds::DataReader* results_reader = nullptr;
  fdds::DataReader* status_reader = nullptr;

  std::atomic<bool> stop{false};
  std::mutex evaluate_mutex;  // one evaluate() at a time

  // Guarded by mutex (listener threads and the evaluating thread).
  mutable std::mutex mutex;
  std::condition_variable cv;
  std::map<std::string, Worker> workers;            // by worker id
  std::map<std::string, int> task_readers;          // participant -> matched task readers
  std::map<std::string, int> result_writers;        // participant -> matched result writers
  std::vector<TaskState> batch;                     // the current evaluate()'s tasks
  std::unordered_map<std::uint64_t, std::size_t> index;  // task id -> batch position
  std::deque<std::size_t> ready;                    // batch positions waiting for a worker
  std::vector<std::size_t> finished;                // batch positions finished, progress not yet reported
  std::set<std::uint64_t> completed;                // task ids finished in earlier batches
  std::size_t round_robin = 0;
  double measured_s_per_sim_s = 0;
  std::uint64_t measured_count = 0;
  DdsEvaluatorCounters counters;
};

DdsEvaluator::DdsEvaluator(const dds::ParticipantSettings& participant, std::string run_id,
                           const ClusterConfig& cluster, ExpectedSamples expected_samples)
    : impl_(std::make_unique<Impl>(participant, std::move(run_id), cluster, std::move(expected_samples))) {}

DdsEvaluator::DdsEvaluator(const dds::ParticipantSettings& participant, std::string run_id,
                           const ClusterConfig& cluster, int expected_samples)
    : DdsEvaluator(participant, std::move(run_id), cluster,
                   ExpectedSamples([expected_samples](const FlightSpec&) { return expected_samples; })) {}

DdsEvaluator::~DdsEvaluator() = default;

void DdsEvaluator::request_stop() {
  impl_->stop.store(true);
  impl_->cv.notify_all();
}

std::string DdsEvaluator::describe() const {
  std::lock_guard lock(impl_->mutex);
  int slots = 0;
  for (auto& [id, w] : impl_->workers)
    if (impl_->worker_ready(w)) slots += static_cast<int>(w.slots);
  const int n = impl_->ready_count();
  return "DDS domain " + std::to_string(impl_->participant.domain()) + ", run " + impl_->run_id + ", " +
         std::to_string(n) + " worker" + (n == 1 ? "" : "s") + " (" + std::to_string(slots) + " slots)";
}

int DdsEvaluator::ready_workers() const {
  impl_->participant.enable();
  std::lock_guard lock(impl_->mutex);
  impl_->check_time(Clock::now());
  return impl_->ready_count();
}

DdsEvaluatorCounters DdsEvaluator::counters() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->counters;
}

dds::Participant& DdsEvaluator::participant() { return impl_->participant; }

bool DdsEvaluator::wait_for_workers(std::chrono::duration<double> timeout, int min_workers) {
  impl_->participant.enable();
  const auto end = Clock::now() + std::chrono::duration_cast<Clock::duration>(timeout);
  auto next_log = Clock::now() + std::chrono::seconds(2);
  std::unique_lock lock(impl_->mutex);
  for (;;) {
    impl_->check_time(Clock::now());
    if (impl_->ready_count() >= min_workers) return true;
    const auto now = Clock::now();
    if (now >= end || impl_->stop.load()) return false;
    if (now >= next_log) {
      spdlog::info("waiting for workers on domain {} ... ({} of {} there; start `flock-worker --domain {}`){}",
                   impl_->participant.domain(), impl_->ready_count(), min_workers, impl_->participant.domain(),
                   impl_->not_ready_reasons());
      next_log = now + std::chrono::seconds(5);
    }
    impl_->cv.wait_until(lock, std::min(end, now + std::chrono::milliseconds(200)));
  }
}

std::vector<EvalOutcome> DdsEvaluator::evaluate(std::span<const EvalTask> tasks, const Progress& progress) {
  Impl& m = *impl_;
  m.participant.enable();
  std::lock_guard one_at_a_time(m.evaluate_mutex);
  std::unique_lock lock(m.mutex);
  m.batch.assign(tasks.size(), {});
  m.index.clear();
  m.ready.clear();
  m.finished.clear();
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    auto& t = m.batch[i];
    t.task = &tasks[i];
    t.wire_spec = to_idl(tasks[i].spec);
    t.expected_robots = tasks[i].spec.flight.robots;
    t.expected_samples = m.expected_samples ? m.expected_samples(tasks[i].spec) : -1;
    t.sim_s = flight_sim_s(tasks[i].spec);
    t.queued = true;
    m.index[tasks[i].task_id] = i;
    m.ready.push_back(i);
  }
  std::size_t done = 0;
  auto next_log = Clock::now() + std::chrono::seconds(10);
  while (done < tasks.size()) {
    if (m.stop.load()) {
      m.batch.clear();
      m.index.clear();
      m.ready.clear();
      throw EvaluationStopped();
    }
    const auto now = Clock::now();
    m.check_time(now);
    std::vector<Impl::Send> sends = m.plan(now);
    std::vector<std::size_t> finished;
    finished.swap(m.finished);
    if (!m.ready.empty() && m.ready_count() == 0 && now >= next_log) {
      spdlog::info("waiting for workers on domain {} ... ({} task(s) queued){}", m.participant.domain(),
                   m.ready.size(), m.not_ready_reasons());
      next_log = now + std::chrono::seconds(10);
    }
    if (!sends.empty() || !finished.empty()) {
      lock.unlock();  // never call into Fast DDS or the caller while holding the state lock
      for (auto& s : sends) {
        if (!m.tasks_writer->write(&s.task))
          spdlog::error("cannot publish task {}/{} attempt {}", s.task.run_id(), s.task.task_id(), s.task.attempt());
      }
      for (std::size_t i : finished) {
        ++done;
        if (progress) progress(m.batch[i].outcome, done, tasks.size());
      }
      lock.lock();
      continue;
    }
    m.cv.wait_for(lock, std::chrono::milliseconds(100));
  }
  std::vector<EvalOutcome> outcomes;
  outcomes.reserve(tasks.size());
  for (auto& t : m.batch) {
    m.completed.insert(t.task->task_id);
    outcomes.push_back(std::move(t.outcome));
  }
  m.batch.clear();
  m.index.clear();
  return outcomes;
}

}  // namespace privflock
