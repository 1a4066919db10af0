// flock-monitor's model of a domain: the latest RunProgress per run and the
// latest WorkerStatus per worker, when each was last heard, and whether a
// worker is still there. Fed by samples (from DDS in flock-monitor, by hand in
// the tests); knows nothing of DDS itself, and takes the time as an argument
// so that lost detection can be tested without waiting.
//
// A worker is
// - alive: heard within lost_after_s() (lease × 1.5: it heartbeats every lease/3,
//   so this is 4.5 missed heartbeats);
// - lost:  not heard for longer than that (tick()), or the DDS writer that last
//   published it went away without disposing it (on_writer_gone(): liveliness
//   lost or the writer unmatched, which the participant lease triggers);
// - left:  it disposed its instance (a clean exit).
// A new sample makes a lost or left worker alive again ("back").
//
// A worker is incompatible with a run when the run's coordinator advertises a
// calibration digest (RunProgress.calibration_digest) and the worker's
// differs or is missing: that coordinator gives it no flights
// (coordinator/cluster/dispatch_ledger.hpp). Only runs still going count
// (not finished, coordinator not gone).
//
// Not thread-safe: the caller serialises every call (flock-monitor holds a mutex).
#pragma once

#include <chrono>
#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include <privflock_idl/status.h>

namespace privflock::monitor {

using Clock = std::chrono::steady_clock;
using TimePoint = Clock::time_point;

enum class Presence { alive, lost, left };
const char* to_string(Presence p);
const char* to_string(idl::WorkerState s);   // "idle", "busy", "draining", "stopped"
const char* to_string(idl::RunPhase p);      // "starting", "pretraining", "evolving", ...

struct WorkerEntry {
  idl::WorkerStatus status;   // latest valid sample
  std::string writer;         // opaque id of the DDS writer that published it ("" = unknown)
  TimePoint first_heard{};
  TimePoint last_heard{};
  Presence presence = Presence::alive;
  std::string gone_reason;    // why lost / left ("" while alive)
  TimePoint gone_at{};        // when it became lost / left
};

struct RunEntry {
  idl::RunProgress progress;  // latest valid sample
  std::string writer;
  TimePoint first_heard{};
  TimePoint last_heard{};
  bool coordinator_gone = false;  // its writer went away or it disposed the run
};

enum class EventKind {
  run_appeared,          // first sample of a run
  run_phase,             // a run changed phase
  generation_finished,   // a run's best-F/Υ history grew by one entry (entry g = generation g, 0 = initial population)
  run_finished,          // phase became done / failed
  run_coordinator_gone,  // the run's writer went away before the run finished
  worker_joined,         // first sample of a worker
  worker_back,           // a lost / left worker was heard again
  worker_lost,           // heartbeat timeout or writer gone
  worker_left,           // disposed (clean exit)
  worker_incompatible,   // a running run's coordinator refuses an alive worker for its calibration digest
};
const char* to_string(EventKind k);

struct MonitorEvent {
  EventKind kind;
  std::string id;        // run id or worker id
  std::string text;      // one human-readable line, without timestamp
  TimePoint at{};
  std::uint32_t generation = 0;              // generation_finished: which one (0 = the initial population)
  double best_flocking_loss = 0, best_genetic_loss = 0;  // generation_finished: F, Υ of that generation
};

class MonitorState {
 public:
  // `lease_s` is the workers' liveliness lease (flock-worker --lease); > 0.
  explicit MonitorState(double lease_s = 3.0);

  // A valid sample. `writer` identifies the DDS writer (may be "").
  void on_worker_sample(const idl::WorkerStatus& s, const std::string& writer, TimePoint now);
  void on_run_sample(const idl::RunProgress& p, const std::string& writer, TimePoint now);
  // The instance was disposed (worker: left; run: coordinator gone unless finished).
  // Unknown ids are ignored.
  void on_worker_disposed(const std::string& worker_id, TimePoint now);
  void on_run_disposed(const std::string& run_id, TimePoint now);
  // A DDS writer went away (liveliness lost, or unmatched): every alive worker
  // last published by it becomes lost, every run's coordinator gone.
  void on_writer_gone(const std::string& writer, const std::string& why, TimePoint now);
  // Marks workers not heard within lost_after_s() as lost.
  void tick(TimePoint now);

  // Events since the last call, oldest first.
  std::vector<MonitorEvent> take_events();

  const std::map<std::string, WorkerEntry>& workers() const { return workers_; }
  const std::map<std::string, RunEntry>& runs() const { return runs_; }
  double lease_s() const { return lease_s_; }
  double lost_after_s() const { return lease_s_ * 1.5; }
  std::uint64_t samples_seen() const { return samples_; }
  // When a run or worker id was seen for the first time (epoch when none yet).
  TimePoint last_new_instance() const { return last_new_instance_; }
  std::size_t lost_workers() const;
  // Ids of the runs still going whose coordinator refuses alive worker `w`
  // for its calibration digest (empty for a lost or left worker).
  std::vector<std::string> refusing_runs(const WorkerEntry& w) const;
  // Alive workers run `r` refuses, by id (none once it finished or its coordinator went).
  std::vector<std::string> refused_workers(const RunEntry& r) const;

 private:
  void mark_gone(WorkerEntry& w, Presence p, const std::string& why, TimePoint now);
  void push(EventKind kind, const std::string& id, std::string text, TimePoint at);
  void report_incompatible(TimePoint now);

  double lease_s_;
  std::map<std::string, WorkerEntry> workers_;
  std::map<std::string, RunEntry> runs_;
  std::vector<MonitorEvent> events_;
  std::uint64_t samples_ = 0;
  TimePoint last_new_instance_{};
  std::set<std::tuple<std::string, std::string, std::uint64_t>> reported_;  // (worker, run, its digest) named once
};

// Whether run `r`'s coordinator refuses worker `w` for its calibration digest
// (both alive; see the header comment).
bool incompatible(const WorkerEntry& w, const RunEntry& r);

}  // namespace privflock::monitor
