#include "coordinator/cluster/dds_evaluator.hpp"

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <map>
#include <mutex>
#include <set>
#include <span>
#include <stdexcept>
#include <utility>
#include <vector>

#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <privflock_idl/flight.h>
#include <privflock_idl/status.h>
#include <spdlog/spdlog.h>

#include "common/wire.hpp"
#include "coordinator/cluster/dispatch_ledger.hpp"
#include "worker/calibration.hpp"

namespace privflock {

namespace fdds = eprosima::fastdds::dds;
using Clock = std::chrono::steady_clock;

namespace {

// Attempts for one worker beyond this go in further samples (a task is ~2 KB).
constexpr std::size_t kMaxTasksPerSample = 32;

// The participant part (GUID prefix) of an entity's instance handle.
std::string participant_key(const fdds::InstanceHandle_t& handle) {
  const auto guid = eprosima::fastrtps::rtps::iHandle2GUID(handle);
  return std::string(reinterpret_cast<const char*>(guid.guidPrefix.value), 12);
}

// An instance handle as a key: its 16 bytes, or "" when it was never set.
std::string instance_key(const fdds::InstanceHandle_t& handle) {
  std::string key;
  if (!handle.isDefined()) return key;
  for (std::size_t i = 0; i < 16; ++i) key.push_back(static_cast<char>(handle.value[i]));
  return key;
}

WorkerReport worker_report(const idl::WorkerStatus& st, const fdds::SampleInfo& info) {
  WorkerReport w;
  w.worker_id = st.worker_id();
  w.host = st.host();
  w.participant = participant_key(info.publication_handle);
  w.instance = instance_key(info.instance_handle);
  w.sequence = st.sequence_number();
  w.slots = st.slots();
  w.prefetch = st.prefetch();
  w.busy = st.busy();
  w.free_slots = st.free_slots();
  w.accepting = st.accepting();
  w.stopped = st.state() == idl::WORKER_STOPPED;
  w.calibration_digest = st.calibration_digest();
  return w;
}

// The ledger's view of `r`; its problem() and content() read `r`, so use it only while `r` lives.
ResultReport result_report(const idl::FlightResult& r, const fdds::SampleInfo& info) {
  ResultReport out;
  out.run_id = r.run_id();
  out.task_id = r.task_id();
  out.attempt = r.attempt();
  out.worker_id = r.worker_id();
  out.participant = participant_key(info.publication_handle);
  out.kind = r.status() == idl::RESULT_HANDED_BACK ? ResultKind::handed_back
             : r.status() == idl::RESULT_ERROR     ? ResultKind::error
                                                   : ResultKind::ok;  // an unknown status value reads as ok
  out.error = r.error();
  out.problem = [&r](int robots, int samples) { return result_problem(r, robots, samples); };
  out.content = [&r] { return from_idl(r); };
  return out;
}

// The participants on the domain, from discovery, by GUID prefix: what a
// coordinator can name when a worker's process is there but none of its
// statuses arrive (a DDS path that discovery set up in one direction only).
class PeerWatch : public fdds::DomainParticipantListener {
 public:
  void on_participant_discovery(fdds::DomainParticipant*, eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
    using Status = eprosima::fastrtps::rtps::ParticipantDiscoveryInfo::DISCOVERY_STATUS;
    const std::string key(reinterpret_cast<const char*>(info.info.m_guid.guidPrefix.value), 12);
    std::lock_guard lock(mutex_);
    if (info.status == Status::DISCOVERED_PARTICIPANT)
      peers_[key] = Peer{info.info.m_participantName.to_string(), Clock::now()};
    else if (info.status == Status::REMOVED_PARTICIPANT || info.status == Status::DROPPED_PARTICIPANT)
      peers_.erase(key);
  }

  // " 'flock-worker w1' on the domain for 12 s, no worker status from it;" for
  // every worker participant discovered more than `after` ago that `heard`
  // says sent no status ("" when none).
  template <class Heard>
  std::string silent_workers(Clock::time_point now, std::chrono::duration<double> after, Heard heard) const {
    std::lock_guard lock(mutex_);
    std::string out;
    for (const auto& [key, peer] : peers_) {
      const std::chrono::duration<double> age = now - peer.since;
      if (peer.name.rfind("flock-worker ", 0) != 0 || age < after || heard(key)) continue;
      out += " '" + peer.name + "' on the domain for " + std::to_string(static_cast<long>(age.count())) +
             " s, no worker status from it;";
    }
    return out;
  }

 private:
  struct Peer {
    std::string name;
    Clock::time_point since;
  };
  mutable std::mutex mutex_;
  std::map<std::string, Peer> peers_;
};

}  // namespace

struct DdsEvaluator::Impl : public fdds::DataReaderListener, public fdds::DataWriterListener {
  Impl(const dds::ParticipantSettings& settings, std::string run, const ClusterConfig& cluster,
       ExpectedSamples expected)
      : run_id_(std::move(run)),
        lease_s_(cluster.lease_s),
        participant_(settings, &peers_),
        ledger_(run_id_, cluster, std::move(expected), calibration().digest) {
    if (run_id_.find('\'') != std::string::npos) throw std::invalid_argument("run id must not contain a quote");
    auto& pub = participant_.publisher();
    auto& sub = participant_.subscriber();
    tasks_writer_ = pub.create_datawriter(&participant_.tasks_topic(), dds::writer_qos(dds::TopicKind::tasks, pub),
                                          static_cast<fdds::DataWriterListener*>(this),
                                          fdds::StatusMask::publication_matched());
    results_reader_ = sub.create_datareader(
        &participant_.results_topic(), dds::reader_qos(dds::TopicKind::results, sub),
        static_cast<fdds::DataReaderListener*>(this),
        fdds::StatusMask::data_available() << fdds::StatusMask::subscription_matched());
    status_reader_ = sub.create_datareader(
        &participant_.workers_topic(), dds::reader_qos(dds::TopicKind::workers, sub),
        static_cast<fdds::DataReaderListener*>(this),
        fdds::StatusMask::data_available() << fdds::StatusMask::subscription_matched()
                                           << fdds::StatusMask::liveliness_changed());
    if (!tasks_writer_ || !results_reader_ || !status_reader_)
      throw std::runtime_error("cannot create the DDS evaluator's readers/writers");
    spdlog::info("DDS evaluator for run '{}' on domain {} (lease {} s, deadline >= {} s, {} attempts); calibration "
                 "digest {} (reference flight {:.1f} ms): only workers advertising it get flights",
                 run_id_, participant_.domain(), cluster.lease_s, cluster.task_timeout_min_s, cluster.max_attempts,
                 digest_hex(calibration().digest), calibration().wall_s * 1e3);
  }

  // Deletes the entities that call back into this object before its state goes.
  ~Impl() override {
    if (results_reader_) participant_.subscriber().delete_datareader(results_reader_);
    if (status_reader_) participant_.subscriber().delete_datareader(status_reader_);
    if (tasks_writer_) participant_.publisher().delete_datawriter(tasks_writer_);
  }

  // ---- Fast DDS listener threads: each call takes mutex_, tells the ledger, wakes the waiters ----

  void on_data_available(fdds::DataReader* reader) override {
    if (reader == status_reader_)
      take_statuses();
    else if (reader == results_reader_)
      take_results();
  }

  // Matched endpoints are counted per remote participant (GUID prefix) by the
  // ledger. (get_matched_publications / get_matched_subscriptions are
  // unsupported in 2.9.1.)
  void on_subscription_matched(fdds::DataReader* reader, const fdds::SubscriptionMatchedStatus& s) override {
    const std::string key = participant_key(s.last_publication_handle);
    std::lock_guard lock(mutex_);
    if (s.current_count_change != 1 && s.current_count_change != -1)
      spdlog::warn("subscription matched change of {} at once", s.current_count_change);
    if (reader == results_reader_) {
      if (s.current_count_change > 0) ledger_.result_writer_matched(key);
      if (s.current_count_change < 0) ledger_.result_writer_unmatched(key);
    } else if (reader == status_reader_ && s.current_count_change < 0) {
      ledger_.status_writer_unmatched(key);
    }
    cv_.notify_all();
  }

  void on_liveliness_changed(fdds::DataReader* reader, const fdds::LivelinessChangedStatus& s) override {
    if (reader != status_reader_ || s.not_alive_count_change <= 0) return;
    std::lock_guard lock(mutex_);
    ledger_.liveliness_lost(participant_key(s.last_publication_handle));
    cv_.notify_all();
  }

  void on_publication_matched(fdds::DataWriter*, const fdds::PublicationMatchedStatus& s) override {
    const std::string key = participant_key(s.last_subscription_handle);
    std::lock_guard lock(mutex_);
    if (s.current_count_change != 1 && s.current_count_change != -1)
      spdlog::warn("publication matched change of {} at once", s.current_count_change);
    if (s.current_count_change > 0) ledger_.task_reader_matched(key);
    if (s.current_count_change < 0) ledger_.task_reader_unmatched(key);
    cv_.notify_all();
  }

  void take_statuses() {
    idl::WorkerStatus st;
    fdds::SampleInfo info;
    while (dds::ok(status_reader_->take_next_sample(&st, &info))) {
      std::lock_guard lock(mutex_);
      if (!info.valid_data) {  // disposed or unregistered: the worker left
        ledger_.status_instance_gone(instance_key(info.instance_handle));
      } else if (!dds::key_matches(st)) {
        // Another worker's instance, or a publisher of another layout
        // (idl/status.idl): its free slots would be booked to the wrong worker.
        if (mismatched_keys_.insert(st.worker_id()).second)
          spdlog::warn("ignoring the status of worker '{}': its worker_key {} is not its id's FNV-1a 128 ({})",
                       st.worker_id(), dds::key_hex(st.worker_key()), dds::key_hex(dds::status_key(st.worker_id())));
      } else {
        ledger_.record_status(worker_report(st, info), Clock::now());
      }
    }
    cv_.notify_all();
  }

  // Every result of a sample is taken in, in its order, under one hold of mutex_.
  void take_results() {
    idl::FlightResults sample;
    fdds::SampleInfo info;
    while (dds::ok(results_reader_->take_next_sample(&sample, &info))) {
      if (!info.valid_data) continue;
      std::lock_guard lock(mutex_);
      ++result_samples_;
      for (const idl::FlightResult& r : sample.results()) ledger_.record_result(result_report(r, info));
    }
    cv_.notify_all();
  }

  // ---- The evaluating thread, without mutex_ ----

  // Publishes the planned attempts of `tasks` (the batch): those for one
  // worker together, in planning order, at most kMaxTasksPerSample to a sample.
  void publish(const std::vector<PlannedAttempt>& planned, std::span<const EvalTask> tasks) {
    std::vector<std::string> order;  // workers in the order of their first attempt
    std::map<std::string, std::vector<const PlannedAttempt*>> by_worker;
    for (const PlannedAttempt& p : planned) {
      auto& list = by_worker[p.worker_id];
      if (list.empty()) order.push_back(p.worker_id);
      list.push_back(&p);
    }
    idl::FlightTasks sample;
    for (const std::string& worker : order) {
      const auto& list = by_worker[worker];
      for (std::size_t first = 0; first < list.size(); first += kMaxTasksPerSample) {
        const std::size_t n = std::min(kMaxTasksPerSample, list.size() - first);
        sample.worker_id(worker);
        sample.tasks().resize(n);
        for (std::size_t i = 0; i < n; ++i) {
          const PlannedAttempt& p = *list[first + i];
          const EvalTask& t = tasks[p.position];
          idl::FlightTask& task = sample.tasks()[i];
          task.run_id(run_id_);
          task.task_id(t.task_id);
          task.worker_id(p.worker_id);
          task.attempt(p.attempt);
          task.generation(static_cast<std::uint32_t>(t.generation));
          task.index(static_cast<std::uint32_t>(t.index));
          task.spec(wire_specs_[p.position]);
        }
        if (tasks_writer_->write(&sample)) {
          task_samples_.fetch_add(1);
        } else {
          for (const auto& task : sample.tasks())
            spdlog::error("cannot publish task {}/{} attempt {}", task.run_id(), task.task_id(), task.attempt());
        }
      }
    }
  }

  // Why workers are missing, for the waiting logs: those whose status came
  // but who are not ready (the ledger says), and worker processes discovered
  // on the domain whose status never came (longer than two leases).
  std::string missing_workers(Clock::time_point now) const {
    return ledger_.not_ready_reasons() +
           peers_.silent_workers(now, std::chrono::duration<double>(2 * lease_s_),
                                 [this](const std::string& key) { return ledger_.heard_from(key); });
  }

  // Constant after construction.
  const std::string run_id_;
  const double lease_s_;
  PeerWatch peers_;  // outlives participant_, which calls it
  dds::Participant participant_;
  fdds::DataWriter* tasks_writer_ = nullptr;
  fdds::DataReader* results_reader_ = nullptr;
  fdds::DataReader* status_reader_ = nullptr;

  // Any thread.
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> task_samples_{0};  // FlightTasks samples written
  std::mutex evaluate_mutex_;  // one evaluate() at a time

  // The evaluating thread only (under evaluate_mutex_): the batch's specs on the wire, by batch position.
  std::vector<idl::FlightSpec> wire_specs_;

  // Guarded by mutex_. Fast DDS calls the listeners above from its threads:
  // status and result samples (take_statuses, take_results) and endpoint
  // matches (on_*_matched) from its receive and discovery threads, lost
  // liveliness and participants from its timed-event thread. The evaluating
  // thread plans and collects; wait_for_workers() and ready_workers() apply
  // timeouts, describe() and counters() read, from any thread.
  mutable std::mutex mutex_;
  std::condition_variable cv_;  // notified whenever the ledger took something in, and by request_stop()
  DispatchLedger ledger_;
  std::set<std::string> mismatched_keys_;  // worker ids already warned about
  std::uint64_t result_samples_ = 0;       // FlightResults samples taken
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
  impl_->stop_.store(true);
  impl_->cv_.notify_all();
}

std::string DdsEvaluator::describe() const {
  std::lock_guard lock(impl_->mutex_);
  const int slots = impl_->ledger_.ready_slots();
  const int n = impl_->ledger_.ready_workers();
  return "DDS domain " + std::to_string(impl_->participant_.domain()) + ", run " + impl_->run_id_ + ", " +
         std::to_string(n) + " worker" + (n == 1 ? "" : "s") + " (" + std::to_string(slots) + " slots)";
}

int DdsEvaluator::ready_workers() const {
  impl_->participant_.enable();
  std::lock_guard lock(impl_->mutex_);
  impl_->ledger_.apply_timeouts(Clock::now());
  return impl_->ledger_.ready_workers();
}

std::uint32_t DdsEvaluator::tasks_held_by(const std::string& worker_id) const {
  std::lock_guard lock(impl_->mutex_);
  return impl_->ledger_.tasks_held_by(worker_id);
}

std::vector<std::string> DdsEvaluator::incompatible_workers() const {
  impl_->participant_.enable();
  std::lock_guard lock(impl_->mutex_);
  return impl_->ledger_.incompatible_workers();
}

std::string DdsEvaluator::missing_workers() const {
  impl_->participant_.enable();
  std::lock_guard lock(impl_->mutex_);
  return impl_->missing_workers(Clock::now());
}

DdsEvaluatorCounters DdsEvaluator::counters() const {
  std::lock_guard lock(impl_->mutex_);
  DdsEvaluatorCounters c = impl_->ledger_.counters();
  c.task_samples = impl_->task_samples_.load();
  c.result_samples = impl_->result_samples_;
  return c;
}

dds::Participant& DdsEvaluator::participant() { return impl_->participant_; }

bool DdsEvaluator::wait_for_workers(std::chrono::duration<double> timeout, int min_workers) {
  Impl& m = *impl_;
  m.participant_.enable();
  const auto end = Clock::now() + std::chrono::duration_cast<Clock::duration>(timeout);
  auto next_log = Clock::now() + std::chrono::seconds(2);
  std::unique_lock lock(m.mutex_);
  for (;;) {
    m.ledger_.apply_timeouts(Clock::now());
    if (m.ledger_.ready_workers() >= min_workers) return true;
    const auto now = Clock::now();
    if (now >= end || m.stop_.load()) return false;
    if (now >= next_log) {
      spdlog::info("waiting for workers on domain {} ... ({} of {} there; start `flock-worker --domain {}`){}",
                   m.participant_.domain(), m.ledger_.ready_workers(), min_workers, m.participant_.domain(),
                   m.missing_workers(now));
      next_log = now + std::chrono::seconds(5);
    }
    m.cv_.wait_until(lock, std::min(end, now + std::chrono::milliseconds(200)));
  }
}

std::vector<EvalOutcome> DdsEvaluator::evaluate(std::span<const EvalTask> tasks, const Progress& progress) {
  Impl& m = *impl_;
  m.participant_.enable();
  std::lock_guard one_at_a_time(m.evaluate_mutex_);
  m.wire_specs_.clear();
  m.wire_specs_.reserve(tasks.size());
  for (const EvalTask& t : tasks) m.wire_specs_.push_back(to_idl(t.spec));
  std::unique_lock lock(m.mutex_);
  m.ledger_.begin_batch(tasks);
  std::size_t done = 0;
  auto next_log = Clock::now() + std::chrono::seconds(10);
  while (done < tasks.size()) {
    if (m.stop_.load()) {
      m.ledger_.abandon_batch();
      throw EvaluationStopped();
    }
    const auto now = Clock::now();
    m.ledger_.apply_timeouts(now);
    const std::vector<PlannedAttempt> planned = m.ledger_.plan_attempts(now);
    const std::vector<std::size_t> finished = m.ledger_.take_finished();
    if (m.ledger_.queued_tasks() > 0 && m.ledger_.ready_workers() == 0 && now >= next_log) {
      spdlog::info("waiting for workers on domain {} ... ({} task(s) queued){}", m.participant_.domain(),
                   m.ledger_.queued_tasks(), m.missing_workers(now));
      next_log = now + std::chrono::seconds(10);
    }
    if (!planned.empty() || !finished.empty()) {
      lock.unlock();  // never call into Fast DDS or the caller while holding the state lock
      m.publish(planned, tasks);
      for (std::size_t i : finished) {
        ++done;
        if (progress) progress(m.ledger_.outcome(i), done, tasks.size());  // finished outcomes stay put
      }
      lock.lock();
      continue;
    }
    m.cv_.wait_for(lock, std::chrono::milliseconds(100));
  }
  return m.ledger_.end_batch();
}

}  // namespace privflock
