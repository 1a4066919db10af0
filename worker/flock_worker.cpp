// flock-worker: a headless flight simulator on the DDS domain (docs/design.md "DDS").
//
// It advertises free slots on "privflock/workers" (TRANSIENT_LOCAL; when a
// slot frees, on stopping, and as a heartbeat every lease/3), reads the tasks addressed to it
// through a content filter on worker_id, simulates them on a pool of `slots`
// threads and publishes one result per task attempt on "privflock/results".
// It serves every run on the domain.
//
// Queue-ahead (--prefetch K or auto, the default): it accepts up to slots + K
// tasks and advertises that (WorkerStatus.prefetch / accepting), so a finished
// flight is followed by the next one at once instead of after a result ->
// status -> dispatch round trip. `auto` starts at 1 and sizes K so that the
// queue holds about kQueueAheadS of flights at the pace this worker measures
// (at most 16 per slot): deep for short flights, 1 for long ones. Queued tasks
// start in FIFO order, alternating between runs when several runs have tasks
// queued here. A task beyond slots + K, or one that arrives while stopping, is
// handed back (RESULT_HANDED_BACK).
//
// Samples carry several tasks and results (idl/flight.idl FlightTasks,
// FlightResults): Fast DDS costs ~0.1 ms of CPU per sample on each side. The
// result of a short flight (under kHoldBelowS of wall time) is held back while
// the next queued flight starts at once, and goes out with later ones: when
// the last queued flight starts, when half the worker's places are held, after
// kMaxHoldS, or when the worker stops. Hand-backs go out at once.
// SIGINT/SIGTERM: stop taking work, hand back queued tasks, finish running
// flights, exit 0; a second signal hands back the running ones too and exits at once.
//
// Calibration (worker/calibration.hpp): before joining it flies the reference
// flight and advertises its digest (WorkerStatus.calibration_digest);
// coordinators dispatch only to workers whose digest equals their own.
// PRIVFLOCK_TEST_PERTURB_DIGEST=1 (tests only) advertises a different digest,
// so that a test can show a mismatching worker refused.
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <csignal>
#include <cstdlib>
#include <deque>
#include <exception>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include <CLI/CLI.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <privflock_idl/flight.h>
#include <privflock_idl/status.h>
#include <spdlog/spdlog.h>

#include "common/build_info.hpp"
#include "common/cli.hpp"
#include "common/config.hpp"
#include "common/dds.hpp"
#include "common/dds_security.hpp"
#include "common/wire.hpp"
#include "worker/calibration.hpp"
#include "worker/simulator.hpp"

namespace privflock {
namespace {

namespace fdds = eprosima::fastdds::dds;
using Clock = std::chrono::steady_clock;

std::atomic<int> g_signals{0};
extern "C" void on_signal(int) { g_signals.fetch_add(1); }

constexpr int kAutoPrefetch = -1;

struct WorkerOptions {
  int slots = 0;                // flights at once (threads); 0 = one per core
  int prefetch = kAutoPrefetch; // tasks accepted beyond `slots`, queued to start the instant a slot frees
  std::string name;             // worker id; "" = host:pid
  std::optional<int> domain;    // DDS domain; unset = FLOCK_DOMAIN or 73
  std::string profile;          // Fast DDS XML profiles file
  std::string security;         // DDS Security node folder ("" = plain DDS)
  double lease_s = 3.0;         // liveliness lease (s)
  bool calibration_only = false;  // --calibration: print the digest and exit
};

// Test-only: PRIVFLOCK_TEST_PERTURB_DIGEST=1 makes this worker advertise a
// digest that no coordinator has, as a worker on an incompatible CPU or build
// would. Never set it in production.
constexpr std::uint64_t kTestPerturbation = 0x7e57'0000'0000'0001ull;

// The digest this worker advertises: its calibration, perturbed in tests.
std::uint64_t advertised_digest() {
  std::uint64_t d = calibration().digest;
  if (const char* p = std::getenv("PRIVFLOCK_TEST_PERTURB_DIGEST"); p && std::string(p) == "1") {
    d ^= kTestPerturbation;
    spdlog::warn("PRIVFLOCK_TEST_PERTURB_DIGEST=1 (tests only): advertising calibration digest {} instead of {}",
                 digest_hex(d), digest_hex(calibration().digest));
  }
  return d;
}

std::string host_name() {
  char buf[256] = {0};
  if (gethostname(buf, sizeof buf - 1) != 0) return "unknown-host";
  return buf;
}

using TaskKey = std::tuple<std::string, std::uint64_t, std::uint32_t>;  // run, task, attempt

// --prefetch auto: the queue holds about this much flying time per slot, at most
// kMaxAutoPrefetchPerSlot tasks per slot.
constexpr double kQueueAheadS = 0.02;
constexpr int kMaxAutoPrefetchPerSlot = 16;
// Results of flights shorter than this (wall time) may be held back and sent
// with later ones, for at most kMaxHoldS; at most kMaxResultsPerSample, and
// kMaxSampleObservationBytes of observations, to a sample.
constexpr double kHoldBelowS = 0.01;
constexpr double kMaxHoldS = 0.05;
constexpr std::size_t kMaxResultsPerSample = 32;
constexpr std::size_t kMaxSampleObservationBytes = 512 * 1024;

// --prefetch auto: tasks to queue per `slots` slots for flights of `flight_s`
// seconds of wall time (1 before any flight was measured).
int auto_prefetch(int slots, double flight_s) {
  if (!(flight_s > 0)) return 1;
  const double want = std::ceil(kQueueAheadS * slots / flight_s);
  return static_cast<int>(std::clamp(want, 1.0, static_cast<double>(kMaxAutoPrefetchPerSlot * slots)));
}

// A worker's participant: on the built-in loopback transports it announces
// itself only to the first local participant ids (where coordinators and
// monitors sit; they reach every worker) and sizes its SHM segment from its slots.
dds::ParticipantSettings participant_settings(const WorkerOptions& o, int domain, const std::string& id, int slots) {
  dds::ParticipantSettings s{domain, o.profile, o.lease_s, "flock-worker " + id, o.security};
  s.local_peers = dds::kWorkerLocalPeers;
  s.shm_segment_bytes = dds::worker_shm_segment_bytes(slots);
  return s;
}

class Worker : public fdds::DataReaderListener {
 public:
  explicit Worker(const WorkerOptions& o)
      : host_(host_name()),
        id_(o.name.empty() ? host_ + ":" + std::to_string(getpid()) : o.name),
        slots_(o.slots > 0 ? o.slots : std::max(1u, std::thread::hardware_concurrency())),
        auto_prefetch_(o.prefetch == kAutoPrefetch),
        lease_s_(o.lease_s),
        digest_(advertised_digest()),
        domain_(dds::resolve_domain(o.domain, ClusterConfig{}.domain)),
        participant_(participant_settings(o, domain_, id_, slots_)) {
    prefetch_ = accept_prefetch_ = auto_prefetch_ ? 1 : std::max(0, o.prefetch);
    auto& pub = participant_.publisher();
    auto& sub = participant_.subscriber();
    status_writer_ = pub.create_datawriter(&participant_.workers_topic(), dds::writer_qos(dds::TopicKind::workers, pub));
    results_writer_ =
        pub.create_datawriter(&participant_.results_topic(), dds::writer_qos(dds::TopicKind::results, pub));
    auto& filtered = participant_.worker_tasks_topic(id_);
    tasks_reader_ = sub.create_datareader(&filtered, dds::reader_qos(dds::TopicKind::tasks, sub), this,
                                          fdds::StatusMask::data_available());
    if (!status_writer_ || !results_writer_ || !tasks_reader_)
      throw std::runtime_error("cannot create the worker's DDS readers/writers");
    participant_.enable();
    started_ = Clock::now();
    spdlog::info("flock-worker '{}' joined DDS domain {} with {} slot{}, prefetch {}{}, calibration digest {} "
                 "(reference flight {:.1f} ms)",
                 id_, domain_, slots_, slots_ == 1 ? "" : "s", auto_prefetch_ ? "auto" : std::to_string(prefetch_),
                 o.profile.empty() ? "" : " (profile " + o.profile + ")", digest_hex(digest_),
                 calibration().wall_s * 1e3);
    publish_status();
    for (int i = 0; i < slots_; ++i) pool_.emplace_back([this] { run_pool(); });
  }

  ~Worker() override {
    {
      std::lock_guard lock(mutex_);
      quit_ = true;
    }
    cv_.notify_all();
    pool_.clear();  // joins
    // The reader calls back into this object: delete it before the state goes.
    if (tasks_reader_) participant_.subscriber().delete_datareader(tasks_reader_);
  }

  // Main loop: heartbeats every lease/3 until a signal (seen within 0.1 s),
  // then drains. Returns the exit code. It sleeps rather than wait on cv_: a
  // waiter there was woken twice per flight by the pool's and the listener's
  // notifications (two context switches per flight for nothing).
  int run() {
    const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(lease_s_ / 3.0));
    auto next_status = Clock::now() + period;
    while (g_signals.load() == 0) {
      // Every 20 ms while results are held back (so none waits much past kMaxHoldS), else every 100 ms.
      const auto nap = std::chrono::milliseconds(holding_.load() ? 20 : 100);
      std::this_thread::sleep_for(std::min<Clock::duration>(nap, period));
      if (holding_.load()) flush_results_older_than(kMaxHoldS);
      if (Clock::now() >= next_status) {
        publish_status();
        next_status = Clock::now() + period;
      }
    }
    drain();
    return 0;
  }

  // Fast DDS listener thread: tasks addressed to this worker, in their order;
  // the hand-backs among them go out together.
  void on_data_available(fdds::DataReader* reader) override {
    idl::FlightTasks sample;
    fdds::SampleInfo info;
    std::vector<idl::FlightResult> handed_back;
    while (dds::ok(reader->take_next_sample(&sample, &info))) {
      if (!info.valid_data) continue;  // an unregistration
      if (sample.worker_id() != id_) continue;
      for (idl::FlightTask& task : sample.tasks())
        if (task.worker_id() == id_) on_task(std::move(task), handed_back);
    }
    write_results(std::move(handed_back));
  }

 private:
  struct Job {
    idl::FlightTask task;
  };

  // Queues `task`, or adds its hand-back to `handed_back`.
  void on_task(idl::FlightTask&& task, std::vector<idl::FlightResult>& handed_back) {
    const TaskKey key = key_of(task);
    std::string refuse;
    {
      std::lock_guard lock(mutex_);
      if (held_.count(key)) return;  // a repeat of a task this worker holds
      if (draining_)
        refuse = "worker " + id_ + " is stopping";
      else if (static_cast<int>(queue_.size() + running_tasks_.size()) >= slots_ + accept_prefetch_)
        refuse = "worker " + id_ + " has no free slot or queue place";
      else {
        held_.insert(key);
        queue_.push_back(Job{std::move(task)});
      }
    }
    if (!refuse.empty()) {
      spdlog::info("handing back task {}/{} attempt {}: {}", task.run_id(), task.task_id(), task.attempt(), refuse);
      handed_back.push_back(hand_back_result(task, refuse));
      return;
    }
    // No status here: the coordinator counts what it sent, and the result (or
    // the status after a flight that frees a slot, and the heartbeat) tell it the rest. One fewer write and one
    // fewer wake-up on the coordinator per flight: +2 % throughput on 2 cores
    // with 25 s flights (bench_dds BM_Flights_DdsVsLocal/20, 0.90-0.92 -> 0.93).
    cv_.notify_one();  // a pool thread (the main loop does not wait on cv_)
  }

  // The next queued job, marked running (caller holds mutex_). FIFO, except that
  // when several runs have tasks queued, it skips to the oldest one of a run
  // other than the one started last, so runs sharing this worker alternate.
  Job start_next_locked() {
    auto it = queue_.begin();
    for (auto j = queue_.begin(); j != queue_.end(); ++j)
      if (j->task.run_id() != last_started_run_) {
        it = j;
        break;
      }
    Job job = std::move(*it);
    queue_.erase(it);
    running_tasks_.insert(key_of(job.task));
    last_started_run_ = job.task.run_id();
    return job;
  }

  void run_pool() {
    for (;;) {
      Job job;
      {
        std::unique_lock lock(mutex_);
        cv_.wait(lock, [&] { return quit_ || (!queue_.empty() && !draining_); });
        if (quit_) return;
        job = start_next_locked();
      }
      // No status here: starting a queued task changes neither busy nor
      // accepting, and on_task published the acceptance already.
      // Flights back to back: the next queued one is taken as soon as one ends,
      // before its result is published; one status covers both changes.
      while (run_job(job)) {
      }
    }
  }

  // Simulates `job`, then publishes its result (or holds it back, see the
  // file comment) and a status. When a queued job can start at once (checked
  // under the lock that ends this one), it is marked running there and
  // returned in `job` (true); false when the pool thread must wait for work.
  bool run_job(Job& job) {
    const idl::FlightTask t = std::move(job.task);
    spdlog::info("task {}/{} attempt {} (generation {}, index {}) started", t.run_id(), t.task_id(), t.attempt(),
                 t.generation(), t.index());
    const auto t0 = Clock::now();
    FlightResult result = simulate(t);
    const auto t1 = Clock::now();
    const double wall_s = std::chrono::duration<double>(t1 - t0).count();
    result.wall_time_s = wall_s;
    const bool ok = result.status == FlightStatus::ok;
    // Takes only the observations out of `result`: its error stays for the log below.
    idl::FlightResult wire = result_sample(t, std::move(result), ok ? idl::RESULT_OK : idl::RESULT_ERROR);
    bool publish = true;
    bool next = false;
    bool draining = false;
    std::vector<idl::FlightResult> out;
    {
      std::lock_guard lock(mutex_);
      const TaskKey key = key_of(t);
      running_tasks_.erase(key);
      held_.erase(key);
      if (handed_back_running_.erase(key)) publish = false;  // already handed back on a 2nd signal
      (ok ? flights_done_ : flights_failed_)++;
      flight_s_ = flight_s_ > 0 ? 0.8 * flight_s_ + 0.2 * wall_s : wall_s;
      if (!quit_ && !draining_ && !queue_.empty()) {
        job = start_next_locked();  // running from now on: a drain no longer hands it back
        next = true;
      }
      draining = draining_ || quit_;
      if (publish) {
        if (outbox_.empty()) outbox_since_ = t1;
        outbox_.push_back(std::move(wire));
      }
      // Held back only while a flight follows at once and more wait behind it (so
      // that the coordinator can refill the queue while the last one flies), and
      // within the limits above.
      const bool hold = next && !queue_.empty() && !draining && wall_s < kHoldBelowS &&
                        static_cast<int>(outbox_.size()) < std::max(1, (slots_ + accept_prefetch_) / 2) &&
                        std::chrono::duration<double>(t1 - outbox_since_).count() < kMaxHoldS;
      if (!hold) out.swap(outbox_);
      holding_.store(!outbox_.empty());
    }
    write_results(std::move(out));
    if (publish && ok)
      spdlog::info("task {}/{} attempt {} ok in {:.3f} s", t.run_id(), t.task_id(), t.attempt(), wall_s);
    else if (publish)
      spdlog::warn("task {}/{} attempt {} failed in {:.3f} s: {}", t.run_id(), t.task_id(), t.attempt(), wall_s,
                   result.error);
    if (draining) cv_.notify_all();  // drain() waits for the running flights to end
    // A status only when a slot is free now (any coordinator may fill it) or
    // while stopping. When the next queued flight started at once, the slots
    // stay full and only a queue place freed: the coordinator whose result
    // this is takes it back from the result itself (DispatchLedger), others
    // see it in the next heartbeat. One write fewer per flight here, one
    // wake-up fewer on every coordinator and monitor.
    if (!next || draining) publish_status();
    return next;
  }

  // Never throws: an invalid spec or any failure becomes an error result.
  static FlightResult simulate(const idl::FlightTask& t) {
    FlightResult r;
    // Every task of a run carries the same flight section: decoded once per pool thread.
    thread_local FlightSectionCache flight_section;
    try {
      FlightSpec spec = from_idl(t.spec(), flight_section);
      return simulate_flight(spec);
    } catch (const ConfigError& e) {
      r.error = std::string("invalid flight spec: ") + e.what();
    } catch (const std::exception& e) {
      r.error = std::string("flight failed: ") + e.what();
    } catch (...) {
      r.error = "flight failed: unknown exception";
    }
    r.status = FlightStatus::error;
    return r;
  }

  static TaskKey key_of(const idl::FlightTask& t) { return {t.run_id(), t.task_id(), t.attempt()}; }

  idl::FlightResult hand_back_result(const idl::FlightTask& t, const std::string& why) {
    FlightResult r;
    r.status = FlightStatus::error;
    r.error = why;
    return result_sample(t, std::move(r), idl::RESULT_HANDED_BACK);
  }

  // The wire form of the result `r` of task `t`; takes the observations out of `r`.
  idl::FlightResult result_sample(const idl::FlightTask& t, FlightResult&& r, idl::ResultStatus status) const {
    idl::FlightResult w;
    try {
      w = to_idl(std::move(r));
    } catch (const std::exception& e) {
      w = idl::FlightResult{};
      w.error(std::string("cannot encode result: ") + e.what());
      status = idl::RESULT_ERROR;
    }
    w.run_id(t.run_id());
    w.task_id(t.task_id());
    w.attempt(t.attempt());
    w.worker_id(id_);
    w.status(status);
    return w;
  }

  // Publishes `results` in order, at most kMaxResultsPerSample and (beyond the
  // first) kMaxSampleObservationBytes of observations to a sample.
  void write_results(std::vector<idl::FlightResult>&& results) {
    idl::FlightResults sample;
    sample.worker_id(id_);
    std::size_t bytes = 0;
    const auto send = [&] {
      if (sample.results().empty()) return;
      if (!results_writer_->write(&sample))
        for (const auto& r : sample.results())
          spdlog::error("cannot publish the result of task {}/{} attempt {}", r.run_id(), r.task_id(), r.attempt());
      sample.results().clear();
      bytes = 0;
    };
    for (auto& r : results) {
      const std::size_t b = r.observations().size() * sizeof(float);
      const bool full = sample.results().size() >= kMaxResultsPerSample ||
                        (!sample.results().empty() && bytes + b > kMaxSampleObservationBytes);
      if (full) send();
      bytes += b;
      sample.results().push_back(std::move(r));
    }
    send();
  }

  // Publishes the held-back results if the oldest was held longer than `age_s` (0: any).
  void flush_results_older_than(double age_s) {
    std::vector<idl::FlightResult> out;
    {
      std::lock_guard lock(mutex_);
      if (outbox_.empty() || std::chrono::duration<double>(Clock::now() - outbox_since_).count() < age_s) return;
      out.swap(outbox_);
      holding_.store(false);
    }
    write_results(std::move(out));
  }

  void publish_status(std::optional<idl::WorkerState> forced = std::nullopt) {
    idl::WorkerStatus s;
    // status_mutex_ first, for the snapshot too: a snapshot taken before another
    // thread's but numbered after it went out with fewer flights_done than the
    // sample before it (seen under load by interop_cyclone_bridge_run).
    std::lock_guard order(status_mutex_);
    {
      std::lock_guard lock(mutex_);
      const int busy = static_cast<int>(running_tasks_.size() + queue_.size());
      if (auto_prefetch_) {
        // A new depth when the measured pace asks for a quarter more or less. A
        // smaller one is advertised only once it holds no more than that (a
        // status never shows busy > slots + prefetch), and binds a status later:
        // tasks sent on the last status's figure may still be on their way.
        const int target = auto_prefetch(slots_, flight_s_);
        const int previous = prefetch_;
        if (std::abs(target - prefetch_) > prefetch_ / 4 && (target > prefetch_ || busy <= slots_ + target))
          prefetch_ = target;
        accept_prefetch_ = std::max(previous, prefetch_);
      }
      s.busy(static_cast<std::uint32_t>(busy));
      s.free_slots(draining_ ? 0u : static_cast<std::uint32_t>(std::max(0, slots_ - busy)));
      s.prefetch(static_cast<std::uint32_t>(prefetch_));
      s.accepting(draining_ ? 0u : static_cast<std::uint32_t>(std::max(0, slots_ + prefetch_ - busy)));
      s.flights_done(flights_done_);
      s.flights_failed(flights_failed_);
      const double up_s = std::chrono::duration<double>(Clock::now() - started_).count();
      s.flights_per_s(up_s > 0 ? static_cast<double>(flights_done_) / up_s : 0.0);
      s.state(forced ? *forced : draining_ ? idl::WORKER_DRAINING : busy > 0 ? idl::WORKER_BUSY : idl::WORKER_IDLE);
    }
    s.worker_id(id_);
    s.host(host_);
    s.pid(static_cast<std::uint32_t>(getpid()));
    s.version(build_info().version);
    s.build_id(build_id());
    s.calibration_digest(digest_);
    s.slots(static_cast<std::uint32_t>(slots_));
    s.sequence_number(++status_sequence_);
    dds::set_key(s);
    if (!status_writer_->write(&s)) spdlog::warn("cannot publish worker status");
  }

  void drain() {
    std::deque<Job> queued;
    {
      std::lock_guard lock(mutex_);
      draining_ = true;
      queued.swap(queue_);
      for (auto& j : queued) held_.erase(key_of(j.task));
    }
    spdlog::info("stopping: handing back {} queued task(s), finishing {} running", queued.size(), running_count());
    flush_results_older_than(0);
    publish_status();
    std::vector<idl::FlightResult> handed_back;
    for (auto& j : queued) handed_back.push_back(hand_back_result(j.task, "worker " + id_ + " is stopping"));
    write_results(std::move(handed_back));
    for (;;) {
      std::unique_lock lock(mutex_);
      if (running_tasks_.empty()) break;
      if (g_signals.load() > 1) {  // second signal: hand back what is still running
        std::vector<TaskKey> running(running_tasks_.begin(), running_tasks_.end());
        for (auto& k : running) handed_back_running_.insert(k);
        lock.unlock();
        spdlog::warn("second signal: handing back {} running task(s)", running.size());
        flush_results_older_than(0);
        std::vector<idl::FlightResult> handed_back;
        for (auto& [run, task, attempt] : running) {
          idl::FlightTask t;
          t.run_id(run);
          t.task_id(task);
          t.attempt(attempt);
          handed_back.push_back(hand_back_result(t, "worker " + id_ + " stopped during the flight"));
        }
        write_results(std::move(handed_back));
        finish_and_exit();
      }
      cv_.wait_for(lock, std::chrono::milliseconds(200));
    }
    publish_status(idl::WORKER_STOPPED);
    flush();
    idl::WorkerStatus key;
    key.worker_id(id_);
    dds::set_key(key);
    status_writer_->dispose(&key, fdds::HANDLE_NIL);
    flush();
    spdlog::info("flock-worker '{}' stopped ({} flights done, {} failed)", id_, flights_done_, flights_failed_);
  }

  int running_count() {
    std::lock_guard lock(mutex_);
    return static_cast<int>(running_tasks_.size());
  }

  void flush() {
    const eprosima::fastrtps::Duration_t wait(3, 0);
    results_writer_->wait_for_acknowledgments(wait);
    status_writer_->wait_for_acknowledgments(wait);
  }

  [[noreturn]] void finish_and_exit() {
    publish_status(idl::WORKER_STOPPED);
    flush();
    spdlog::info("flock-worker '{}' stopped at once", id_);
    spdlog::shutdown();
    std::_Exit(0);  // flights cannot be interrupted; the results are out
  }

  // Constant after construction.
  const std::string host_;  // this machine's name, once (every status carries it)
  const std::string id_;
  const int slots_;
  const bool auto_prefetch_;  // --prefetch auto
  const double lease_s_;
  const std::uint64_t digest_;  // advertised calibration digest
  const int domain_;
  dds::Participant participant_;
  fdds::DataWriter* status_writer_ = nullptr;
  fdds::DataWriter* results_writer_ = nullptr;
  fdds::DataReader* tasks_reader_ = nullptr;
  Clock::time_point started_;

  // Guarded by mutex_ (touched by the listener thread, pool threads, main loop).
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<Job> queue_;             // accepted, not started
  std::set<TaskKey> held_;            // queued or running
  std::set<TaskKey> running_tasks_;   // started, not finished
  std::set<TaskKey> handed_back_running_;
  std::string last_started_run_;      // run of the job started last (queue alternation)
  int prefetch_ = 1;                  // queue places advertised in the newest status
  int accept_prefetch_ = 1;           // queue places accepted now (>= prefetch_ for a status after a cut)
  double flight_s_ = 0;               // moving average of flights' wall time (s); 0: none yet
  std::vector<idl::FlightResult> outbox_;  // results held back, in finishing order
  Clock::time_point outbox_since_;    // when the oldest of them was held
  std::atomic<bool> holding_{false};  // outbox_ is not empty (read without the lock by the main loop)
  bool draining_ = false;
  bool quit_ = false;
  std::uint64_t flights_done_ = 0;
  std::uint64_t flights_failed_ = 0;

  std::mutex status_mutex_;           // orders status publications with their sequence numbers
  std::uint64_t status_sequence_ = 0;

  std::vector<std::jthread> pool_;    // last: joined first
};

}  // namespace
}  // namespace privflock

int main(int argc, char** argv) {
  using namespace privflock;
  WorkerOptions o;
  CLI::App app{
      "flock-worker: simulates privflock flights for any coordinator on the DDS domain.\n"
      "Advertises its free slots, runs the flights addressed to it and returns the results.\n"
      "SIGINT/SIGTERM: hands back queued tasks, finishes running flights and exits 0\n"
      "(a second signal hands back the running flights too)."};
  app.add_option("--slots", o.slots, "Flights simulated at once, one thread each (default: number of cores)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--name", o.name, "Worker id shown to coordinators and monitors; must be unique on the domain "
                                   "(default: HOST:PID)");
  std::string prefetch = "auto";
  app.add_option("--prefetch", prefetch,
                 "Tasks accepted beyond --slots and queued, so the next flight starts the instant one ends: "
                 "K (0..1024; 0 = none) or auto, which starts at 1 and queues about 20 ms of flights per slot at "
                 "the pace this worker measures, at most 16 per slot (deep for short flights, 1 for long ones). "
                 "Queued tasks are handed back on SIGTERM (default: auto)")
      ->check([](const std::string& v) -> std::string {
        if (v == "auto") return "";
        try {
          std::size_t used = 0;
          const int k = std::stoi(v, &used);
          if (used == v.size() && k >= 0 && k <= 1024) return "";
        } catch (const std::exception&) {
        }
        return "--prefetch must be auto or a whole number in 0..1024, got '" + v + "'";
      });
  app.add_option("--domain", o.domain,
                 "DDS domain id, 0..232 (default: $FLOCK_DOMAIN, else 73; must match the coordinator's)")
      ->check(CLI::Range(0, 232));
  app.add_option("--profile", o.profile,
                 "Fast DDS XML profiles file whose default participant profile sets transports and discovery "
                 "(default: $FASTRTPS_DEFAULT_PROFILES_FILE, else loopback only: SHM + UDP on 127.0.0.1)")
      ->check(CLI::ExistingFile);
  app.add_option("--security", o.security,
                 "DDS Security: this worker's folder made by deploy/security/make-pki.sh (nodes/worker-N: "
                 "identity_ca.pem, cert.pem, key.pem, permissions_ca.pem, governance.p7s, permissions.p7s); "
                 "bad or expired files are refused (exit 2). Not with a Discovery Server");
  app.add_option("--lease", o.lease_s,
                 "Liveliness lease in seconds: coordinators treat this worker as dead when not heard from "
                 "for this long; heartbeats every lease/3 (default: 3)")
      ->check(CLI::Range(0.5, 600.0));
  app.add_flag("--calibration", o.calibration_only,
               "Fly the reference flight, print the calibration digest this worker would advertise (coordinators "
               "use only workers whose digest equals their own) and how long the flight took, and exit");
  if (const int code = privflock::parse_command_line(app, argc, argv); code >= 0) return code;
  o.prefetch = prefetch == "auto" ? kAutoPrefetch : std::stoi(prefetch);
  if (o.name.find('\'') != std::string::npos) {
    std::fprintf(stderr, "--name must not contain a quote (')\n");
    return 2;
  }
  if (const char* lvl = std::getenv("SPDLOG_LEVEL"); lvl && std::string(lvl) == "debug")
    spdlog::set_level(spdlog::level::debug);
  if (!o.security.empty()) {
    try {
      privflock::dds::check_security_dir(o.security);
    } catch (const privflock::dds::SecurityError& e) {
      std::fprintf(stderr, "flock-worker: %s\n", e.what());
      return 2;
    }
  }
  if (o.calibration_only) {
    const std::uint64_t digest = advertised_digest();
    std::printf("calibration digest: %s\nreference flight: %.1f ms\n", digest_hex(digest).c_str(),
                calibration().wall_s * 1e3);
    return 0;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  try {
    Worker worker(o);
    return worker.run();
  } catch (const privflock::dds::SecurityError& e) {
    std::fprintf(stderr, "flock-worker: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    spdlog::error("flock-worker: {}", e.what());
    return 1;
  }
}
