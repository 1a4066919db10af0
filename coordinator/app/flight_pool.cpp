#include "coordinator/app/flight_pool.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>

#include <spdlog/spdlog.h>

#include "coordinator/cluster/local_evaluator.hpp"
#include "worker/simulator.hpp"

namespace privflock {

namespace {

// Observation samples an ok result must carry (-1: the spec is invalid, and
// the worker reports it as an error result).
int expected_samples(const FlightSpec& spec) {
  try {
    return make_schedule(spec).observation_samples;
  } catch (const ConfigError&) {
    return -1;
  }
}

SpawnSettings spawn_settings(const CoordinatorOptions& o, const Experiment& exp, const dds::ParticipantSettings& ps,
                             const std::string& dir) {
  SpawnSettings ss;
  ss.executable = o.worker_exe.empty() ? find_worker_executable() : o.worker_exe;
  ss.count = o.spawn_workers;
  ss.slots = o.worker_slots;
  ss.domain = ps.domain;
  ss.profile = ps.profile;
  ss.security = o.worker_security;
  ss.lease_s = exp.cluster.lease_s;
  ss.name_prefix = "local-" + std::to_string(::getpid());
  ss.log_dir = dir + "/workers";
  return ss;
}

}  // namespace

void SpawnWatch::attach(Evaluator* ev) {
  std::lock_guard lock(mutex_);
  evaluator_ = ev;
  if (ev && !why_.empty()) ev->request_stop();
}

void SpawnWatch::all_dead(const std::string& why) {
  std::lock_guard lock(mutex_);
  why_ = why;
  if (evaluator_) evaluator_->request_stop();
}

std::string SpawnWatch::failure() const {
  std::lock_guard lock(mutex_);
  return why_;
}

FlightPool make_flight_pool(const CoordinatorOptions& o, const Experiment& exp, const std::string& dir,
                            const std::string& run_id) {
  FlightPool pool;
  if (!o.dds()) {
    pool.evaluator = std::make_unique<LocalEvaluator>(o.local_threads);
    return pool;
  }
  dds::ParticipantSettings ps;
  ps.domain = dds::resolve_domain(o.domain, exp.cluster.domain);
  ps.profile = o.profile.empty() ? exp.cluster.profile : o.profile;
  ps.lease_s = exp.cluster.lease_s;
  ps.name = "flock-coordinator " + run_id;
  ps.security = o.security;
  auto dds = std::make_unique<DdsEvaluator>(ps, run_id, exp.cluster, expected_samples);
  pool.dds = dds.get();
  pool.publisher = std::make_unique<ProgressPublisher>(dds->participant(), run_id);
  // Every endpoint exists now: announce (dds::Participant starts disabled).
  dds->participant().enable();
  pool.evaluator = std::move(dds);
  // Spawned workers start after the coordinator's participant: it takes this
  // host's first free participant id, where the workers' unicast discovery
  // looks (dds::kWorkerLocalPeers), and it is listening when they announce.
  if (o.spawn_workers > 0) {
    pool.watch = std::make_unique<SpawnWatch>();
    pool.spawner = std::make_unique<WorkerSpawner>(spawn_settings(o, exp, ps, dir),
                                                   [w = pool.watch.get()](const std::string& why) { w->all_dead(why); });
    pool.watch->attach(pool.evaluator.get());
  }
  spdlog::info("run id {} on DDS domain {}", run_id, ps.domain);
  return pool;
}

bool wait_for_workers(FlightPool& pool, const CoordinatorOptions& o, const SignalStopper& stopper) {
  if (!pool.dds) return true;
  const int want = pool.spawner ? std::max(o.spawn_workers, o.min_workers) : o.min_workers;
  if (want <= 1 && !pool.spawner) return true;
  // Spawned workers are ours: give them 30 s, or 1 s each for a large pool (a
  // 2-core machine starts about 20 a second). Otherwise wait as long as it
  // takes (Ctrl-C stops).
  const double spawn_limit_s = std::max(30.0, 1.0 * o.spawn_workers);
  const auto limit = std::chrono::duration<double>(pool.spawner ? spawn_limit_s : 1e9);
  const auto t0 = std::chrono::steady_clock::now();
  if (pool.dds->wait_for_workers(limit, want)) {
    spdlog::info("{} worker(s) ready after {:.2f} s", pool.dds->ready_workers(),
                 std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    return true;
  }
  if (stopper.stopping()) return false;
  spdlog::warn("only {} of {} workers ready after {:.0f} s; starting anyway", pool.dds->ready_workers(), want,
               spawn_limit_s);
  return true;
}

}  // namespace privflock
