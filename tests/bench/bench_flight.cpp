// Flight simulation throughput: a full default flight (3 s climb, 3 s random
// velocities, 180 s flocking, 240 Hz physics) with the hand-tuned controller
// for N = 9, 25, 50, 100, against a bare Bullet world with the same bodies and
// step count (no controllers, sampling or metrics). The `rtf` counter is the
// real-time factor: simulated seconds per wall-clock second; `rtf_cpu` the
// same per second of the thread's CPU time, which is what to compare on a
// machine shared with other work (wall time then includes waiting for a core).
//
// Targets (one core): N = 9 at >= 2000x and within 1.25x of the bare world;
// N = 100 at >= 400x and within 1.25x of the bare world (issue 16).
//
// Also: the calibration digest every worker and coordinator computes at start
// (worker/calibration.hpp; target: well under a second), and the simulator's
// own sin and log (common/det_math.hpp) against glibc's.
#include <benchmark/benchmark.h>

#include <time.h>

#include <cmath>
#include <vector>

#include "common/chromosome.hpp"
#include "common/det_math.hpp"
#include "common/flight.hpp"
#include "common/rng.hpp"
#include "worker/calibration.hpp"
#include "worker/controllers.hpp"
#include "worker/formation.hpp"
#include "worker/physics_world.hpp"
#include "worker/simulator.hpp"

namespace {

using namespace privflock;

FlightSpec default_spec(int robots) {
  FlightSpec spec;
  spec.flight.robots = robots;
  spec.genes = hand_tuned_genes(0.0, 0.0);
  spec.seed = 7;
  return spec;
}

double flight_seconds(const FlightConfig& f) {
  return f.climb_s + f.random_velocity_s + f.flocking_s;
}

double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Sets rtf (per wall second) and rtf_cpu (per CPU second since cpu0_s).
void set_rtf(benchmark::State& state, double simulated_s, double cpu0_s) {
  state.counters["rtf"] = benchmark::Counter(simulated_s, benchmark::Counter::kIsRate);
  state.counters["rtf_cpu"] = benchmark::Counter(simulated_s / (thread_cpu_s() - cpu0_s));
}

void BM_Flight(benchmark::State& state) {
  const FlightSpec spec = default_spec(static_cast<int>(state.range(0)));
  double simulated = 0.0;
  const double cpu0 = thread_cpu_s();
  for (auto _ : state) {
    const FlightResult r = simulate_flight(spec);
    if (r.status != FlightStatus::ok) {
      state.SkipWithError(r.error.c_str());
      return;
    }
    benchmark::DoNotOptimize(r.stats.alignment_mean);
    simulated += flight_seconds(spec.flight);
  }
  set_rtf(state, simulated, cpu0);
}

// As BM_Flight, but climbing to 8-12 m so that no robot scrapes the ground
// (the reference's drones climbed 6-12 m after take-off): the flight's cost
// without ground contacts, for the overhead ratio against the bare world.
void BM_FlightHighAltitude(benchmark::State& state) {
  FlightSpec spec = default_spec(static_cast<int>(state.range(0)));
  spec.flight.min_altitude_m = 8.0;
  spec.flight.max_altitude_m = 12.0;
  double simulated = 0.0;
  const double cpu0 = thread_cpu_s();
  for (auto _ : state) {
    const FlightResult r = simulate_flight(spec);
    if (r.status != FlightStatus::ok) {
      state.SkipWithError(r.error.c_str());
      return;
    }
    benchmark::DoNotOptimize(r.stats.alignment_mean);
    simulated += flight_seconds(spec.flight);
  }
  set_rtf(state, simulated, cpu0);
}

// The same bodies (lattice at 3 m altitude, moving at 1 m/s), the same number of
// steps, gravity compensation re-applied every step, nothing else: Bullet
// steps every step (no free-flight shortcut), as a bare Bullet world would.
void BM_BareWorld(benchmark::State& state) {
  const FlightSpec spec = default_spec(static_cast<int>(state.range(0)));
  const FlightConfig& f = spec.flight;
  const long steps = static_cast<long>(flight_seconds(f) * f.physics_hz + 0.5);
  std::vector<Vec3> start = diamond_formation(f.robots, f.lattice_spacing_m);
  for (Vec3& p : start) p.z = 3.0;
  const Vec3 hover{0.0, 0.0, f.robot.mass_kg * kGravityMps2};
  double simulated = 0.0;
  const double cpu0 = thread_cpu_s();
  for (auto _ : state) {
    PhysicsWorld world(f.robot, start, f.physics_hz);
    world.set_always_bullet(true);
    for (int i = 0; i < f.robots; ++i) world.set_velocity(i, {1.0, 0.0, 0.0});
    for (long s = 0; s < steps; ++s) {
      for (int i = 0; i < f.robots; ++i) world.apply_force(i, hover);
      world.step();
    }
    benchmark::DoNotOptimize(world.contact_onsets());
    simulated += flight_seconds(f);
  }
  set_rtf(state, simulated, cpu0);
}

// The reference flight and its digest, as at a worker's start.
void BM_Calibration(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(compute_calibration().digest);
}

// 1024 calls over a trajectory's range of arguments (nanoseconds per call = time / 1024).
template <double (*F)(double)>
void BM_Elementary(benchmark::State& state) {
  const double lo = state.range(0) == 0 ? -100.0 : 1e-3;
  const double hi = state.range(0) == 0 ? 100.0 : 1.0;
  std::vector<double> x(1024);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = lo + (hi - lo) * static_cast<double>(i) / x.size();
  for (auto _ : state) {
    double sum = 0;
    for (double v : x) sum += F(v);
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * 1024);
}
double libm_sin(double x) { return std::sin(x); }
double libm_log(double x) { return std::log(x); }
double own_sin(double x) { return det::sin(x); }
double own_log(double x) { return det::log(x); }

}  // namespace

BENCHMARK(BM_Flight)
    ->Arg(9)
    ->Arg(25)
    ->Arg(50)
    ->Arg(100)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_FlightHighAltitude)->Arg(9)->Arg(100)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_BareWorld)
    ->Arg(9)
    ->Arg(25)
    ->Arg(50)
    ->Arg(100)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();


namespace {
// One controller tick for N robots on a jittered square lattice (spacing 3 m,
// altitudes spread over 6 m). ga = 0: hand-tuned genes (radii 200 m: everyone
// sees everyone); ga = 1: GA-range radii (cut-off 3 m, radii 10 m). grid = 0:
// the all-pairs pass; grid = 1: the cell list.
void BM_FlockCommands(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const bool hand_tuned = state.range(1) == 0;
  const auto search = state.range(2) == 0 ? NeighbourSearch::all_pairs : NeighbourSearch::grid;
  Genes g = hand_tuned_genes(0.0, 0.0);
  if (!hand_tuned) g.ali_radius_m = g.coh_radius_m = g.leader_ali_radius_m = g.leader_coh_radius_m = 10.0;
  FlockController c(follower_params(g), leader_params(g), g.omega, search);
  Rng rng(3);
  const int side = static_cast<int>(std::ceil(std::sqrt(n)));
  std::vector<Vec3> p, v(static_cast<std::size_t>(n)), cmd(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i)
    p.push_back({3.0 * (i % side) + rng.uniform(-0.5, 0.5), 3.0 * (i / side) + rng.uniform(-0.5, 0.5),
                 rng.uniform(6.0, 12.0)});
  for (Vec3& vi : v) vi = {rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)};
  for (auto _ : state) {
    c.commands(p, v, 0, {100, 0, 8}, cmd);
    benchmark::DoNotOptimize(cmd.data());
  }
}
}  // namespace
BENCHMARK(BM_FlockCommands)
    ->ArgsProduct({{9, 30, 100}, {0, 1}, {0, 1}})
    ->ArgNames({"N", "ga", "grid"})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Calibration)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Elementary<own_sin>)->Name("BM_Sin/det")->Arg(0);
BENCHMARK(BM_Elementary<libm_sin>)->Name("BM_Sin/glibc")->Arg(0);
BENCHMARK(BM_Elementary<own_log>)->Name("BM_Log/det")->Arg(1);
BENCHMARK(BM_Elementary<libm_log>)->Name("BM_Log/glibc")->Arg(1);

BENCHMARK_MAIN();
