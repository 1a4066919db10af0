#include "tools/monitor_state.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "common/build_info.hpp"

namespace privflock::monitor {

namespace {

std::string fmt_loss(double v) {
  if (!std::isfinite(v)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

bool finished(idl::RunPhase p) { return p == idl::PHASE_DONE || p == idl::PHASE_FAILED; }

}  // namespace

const char* to_string(Presence p) {
  switch (p) {
    case Presence::alive: return "alive";
    case Presence::lost: return "lost";
    case Presence::left: return "left";
  }
  return "?";
}

const char* to_string(idl::WorkerState s) {
  switch (s) {
    case idl::WORKER_IDLE: return "idle";
    case idl::WORKER_BUSY: return "busy";
    case idl::WORKER_DRAINING: return "draining";
    case idl::WORKER_STOPPED: return "stopped";
  }
  return "unknown";
}

const char* to_string(idl::RunPhase p) {
  switch (p) {
    case idl::PHASE_STARTING: return "starting";
    case idl::PHASE_PRETRAINING: return "pretraining";
    case idl::PHASE_EVOLVING: return "evolving";
    case idl::PHASE_FINISHING: return "finishing";
    case idl::PHASE_DONE: return "done";
    case idl::PHASE_FAILED: return "failed";
  }
  return "unknown";
}

const char* to_string(EventKind k) {
  switch (k) {
    case EventKind::run_appeared: return "run_appeared";
    case EventKind::run_phase: return "run_phase";
    case EventKind::generation_finished: return "generation_finished";
    case EventKind::run_finished: return "run_finished";
    case EventKind::run_coordinator_gone: return "run_coordinator_gone";
    case EventKind::worker_joined: return "worker_joined";
    case EventKind::worker_back: return "worker_back";
    case EventKind::worker_lost: return "worker_lost";
    case EventKind::worker_left: return "worker_left";
    case EventKind::worker_incompatible: return "worker_incompatible";
  }
  return "?";
}

MonitorState::MonitorState(double lease_s) : lease_s_(lease_s) {
  if (!(lease_s > 0)) throw std::invalid_argument("the worker lease must be > 0 s, got " + std::to_string(lease_s));
}

void MonitorState::push(EventKind kind, const std::string& id, std::string text, TimePoint at) {
  MonitorEvent e;
  e.kind = kind;
  e.id = id;
  e.text = std::move(text);
  e.at = at;
  events_.push_back(std::move(e));
}

void MonitorState::on_worker_sample(const idl::WorkerStatus& s, const std::string& writer, TimePoint now) {
  ++samples_;
  auto [it, inserted] = workers_.try_emplace(s.worker_id());
  WorkerEntry& w = it->second;
  if (inserted) {
    w.first_heard = now;
    last_new_instance_ = now;
    push(EventKind::worker_joined, s.worker_id(),
         "worker " + s.worker_id() + " joined (host " + s.host() + ", " + std::to_string(s.slots()) + " slots)", now);
  } else if (w.presence != Presence::alive) {
    push(EventKind::worker_back, s.worker_id(),
         "worker " + s.worker_id() + " is back (was " + to_string(w.presence) + ")", now);
    w.presence = Presence::alive;
    w.gone_reason.clear();
  }
  w.status = s;
  w.writer = writer;
  w.last_heard = now;
  report_incompatible(now);
}

void MonitorState::on_run_sample(const idl::RunProgress& p, const std::string& writer, TimePoint now) {
  ++samples_;
  auto [it, inserted] = runs_.try_emplace(p.run_id());
  RunEntry& r = it->second;
  const std::string& id = p.run_id();
  if (inserted) {
    r.first_heard = now;
    last_new_instance_ = now;
    push(EventKind::run_appeared, id,
         "run " + id + " (" + p.experiment_name() + ") appeared: " + to_string(p.phase()) + ", generation " +
             std::to_string(p.generation()) + "/" + std::to_string(p.generations_total()) + ", flights " +
             std::to_string(p.flights_done()) + "/" + std::to_string(p.flights_total()),
         now);
  } else {
    const idl::RunProgress& old = r.progress;
    // Every generation the history grew by (a monitor may miss samples: KEEP_LAST 1).
    // History entry g is generation g; generation 0 is the initial population.
    const std::size_t from = std::min(old.best_genetic_history().size(), old.best_flocking_history().size());
    const std::size_t to = std::min(p.best_genetic_history().size(), p.best_flocking_history().size());
    for (std::size_t g = from; g < to; ++g) {
      MonitorEvent e;
      e.kind = EventKind::generation_finished;
      e.id = id;
      e.at = now;
      e.generation = static_cast<std::uint32_t>(g);
      e.best_flocking_loss = p.best_flocking_history()[g];
      e.best_genetic_loss = p.best_genetic_history()[g];
      e.text = "run " + id + (g == 0 ? std::string(" evaluated its initial population (generation 0)")
                                     : " finished generation " + std::to_string(g) + "/" +
                                           std::to_string(p.generations_total())) +
               ": best F " + fmt_loss(e.best_flocking_loss) + ", best Y " + fmt_loss(e.best_genetic_loss);
      events_.push_back(std::move(e));
    }
    if (old.phase() != p.phase()) {
      if (finished(p.phase()))
        push(EventKind::run_finished, id,
             "run " + id + " " + (p.phase() == idl::PHASE_DONE ? "finished" : "failed") + " after " +
                 std::to_string(p.flights_done()) + " flights: best F " + fmt_loss(p.best_flocking_loss()) +
                 ", best Y " + fmt_loss(p.best_genetic_loss()),
             now);
      else
        push(EventKind::run_phase, id,
             "run " + id + " phase " + to_string(old.phase()) + " -> " + to_string(p.phase()), now);
    }
    if (r.coordinator_gone) r.coordinator_gone = false;  // heard again
  }
  r.progress = p;
  r.writer = writer;
  r.last_heard = now;
  report_incompatible(now);
}

bool incompatible(const WorkerEntry& w, const RunEntry& r) {
  const std::uint64_t ours = r.progress.calibration_digest();
  return ours != 0 && w.presence == Presence::alive && !r.coordinator_gone && !finished(r.progress.phase()) &&
         w.status.calibration_digest() != ours;
}

// One event per worker, run and worker digest, when a run refuses a worker.
void MonitorState::report_incompatible(TimePoint now) {
  for (auto& [wid, w] : workers_)
    for (auto& [rid, r] : runs_) {
      if (!incompatible(w, r) || !reported_.emplace(wid, rid, w.status.calibration_digest()).second) continue;
      const std::uint64_t d = w.status.calibration_digest();
      push(EventKind::worker_incompatible, wid,
           "worker " + wid + " incompatible with run " + rid + ": digest " + digest_hex(d) + " \u2260 coordinator's " +
               digest_hex(r.progress.calibration_digest()) + (d == 0 ? " (it advertises none)" : "") +
               "; it gets none of the run's flights",
           now);
    }
}

std::vector<std::string> MonitorState::refusing_runs(const WorkerEntry& w) const {
  std::vector<std::string> out;
  for (auto& [id, r] : runs_)
    if (incompatible(w, r)) out.push_back(id);
  return out;
}

std::vector<std::string> MonitorState::refused_workers(const RunEntry& r) const {
  std::vector<std::string> out;
  for (auto& [id, w] : workers_)
    if (incompatible(w, r)) out.push_back(id);
  return out;
}

void MonitorState::mark_gone(WorkerEntry& w, Presence p, const std::string& why, TimePoint now) {
  w.presence = p;
  w.gone_reason = why;
  w.gone_at = now;
  const std::string& id = w.status.worker_id();
  if (p == Presence::left)
    push(EventKind::worker_left, id, "worker " + id + " left (" + why + ")", now);
  else
    push(EventKind::worker_lost, id, "worker " + id + " lost (" + why + ")", now);
}

void MonitorState::on_worker_disposed(const std::string& worker_id, TimePoint now) {
  auto it = workers_.find(worker_id);
  if (it == workers_.end() || it->second.presence == Presence::left) return;
  mark_gone(it->second, Presence::left, "disposed: clean exit", now);
}

void MonitorState::on_run_disposed(const std::string& run_id, TimePoint now) {
  auto it = runs_.find(run_id);
  if (it == runs_.end() || it->second.coordinator_gone) return;
  it->second.coordinator_gone = true;
  if (!finished(it->second.progress.phase()))
    push(EventKind::run_coordinator_gone, run_id, "run " + run_id + " was disposed before it finished", now);
}

void MonitorState::on_writer_gone(const std::string& writer, const std::string& why, TimePoint now) {
  if (writer.empty()) return;
  for (auto& [id, w] : workers_)
    if (w.writer == writer && w.presence == Presence::alive) mark_gone(w, Presence::lost, why, now);
  for (auto& [id, r] : runs_) {
    if (r.writer != writer || r.coordinator_gone) continue;
    r.coordinator_gone = true;
    if (!finished(r.progress.phase()))
      push(EventKind::run_coordinator_gone, id, "run " + id + ": coordinator gone (" + why + ")", now);
  }
}

void MonitorState::tick(TimePoint now) {
  const auto limit = std::chrono::duration<double>(lost_after_s());
  for (auto& [id, w] : workers_) {
    if (w.presence != Presence::alive) continue;
    if (now - w.last_heard > limit) {
      char why[96];
      std::snprintf(why, sizeof why, "not heard for %.1f s, lease %.1f s",
                    std::chrono::duration<double>(now - w.last_heard).count(), lease_s_);
      mark_gone(w, Presence::lost, why, now);
    }
  }
}

std::vector<MonitorEvent> MonitorState::take_events() {
  std::vector<MonitorEvent> out;
  out.swap(events_);
  return out;
}

std::size_t MonitorState::lost_workers() const {
  std::size_t n = 0;
  for (auto& [id, w] : workers_) n += w.presence == Presence::lost;
  return n;
}

}  // namespace privflock::monitor
