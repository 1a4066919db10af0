#include "worker/calibration.hpp"

#include <chrono>
#include <cmath>
#include <cstring>
#include <string_view>

#include "common/atomic_file.hpp"
#include "common/det_math.hpp"

namespace privflock {

namespace {

// Appends values as little-endian bytes and digests them all at once.
class Digest {
 public:
  void u64(std::uint64_t v) {
    for (int i = 0; i < 8; ++i) bytes_.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
  }
  void i64(long long v) { u64(static_cast<std::uint64_t>(v)); }
  void f64(double v) {
    std::uint64_t b;
    std::memcpy(&b, &v, sizeof b);
    u64(b);
  }
  void f32(float v) {
    std::uint32_t b;
    std::memcpy(&b, &v, sizeof b);
    u64(b);
  }
  void text(const std::string& s) {
    u64(s.size());
    bytes_ += s;
  }
  std::uint64_t value() const {
    const std::uint64_t h = fnv1a64(std::string_view(bytes_));
    return h == 0 ? 1 : h;
  }

 private:
  std::string bytes_;
};

// Arguments at which elementary_functions_digest() samples sin and log.
constexpr int kProbeArguments = 4096;

}  // namespace

FlightSpec calibration_spec() {
  FlightSpec s;
  FlightConfig& f = s.flight;
  f.robots = 8;
  f.trajectory = TrajectoryKind::sine;
  f.climb_s = 1.0;
  f.min_altitude_m = 2.5;  // one altitude: the random velocities push robots into each other
  f.max_altitude_m = 2.5;
  f.random_velocity_s = 1.0;
  f.random_velocity_mps = 1.0;
  f.flocking_s = 6.0;
  f.settle_s = 1.0;
  f.lattice_spacing_m = 0.6;  // 10 cm apart: Bullet's contact path, not only free flight
  f.noise.observation_std_m = 0.05;
  f.noise.actuation_std_mps = 0.05;
  s.genes = hand_tuned_genes(0.5, -0.5);
  s.genes.sep_cutoff_m = 1.0;
  s.observation_hz = 4.0;
  s.seed = 0x5eed'ca1b'0000'0016ull;
  return s;
}

std::uint64_t flight_digest(const FlightResult& r, const FlightTrace& trace) {
  Digest d;
  d.u64(r.status == FlightStatus::ok ? 0 : 1);
  d.text(r.error);
  d.i64(r.leader_id);
  d.i64(r.robots);
  d.i64(r.observation_samples);
  const FlightStats& s = r.stats;
  for (double v : {s.alignment_mean, s.alignment_var, s.speed_mean_mps, s.speed_var, s.spacing_mean_m, s.spacing_var,
                   s.spacing_var_mean, s.tracking_error_mean_m, s.tracking_error_var, s.min_separation_m,
                   s.connected_fraction, s.first_crash_s})
    d.f64(v);
  for (int v : {s.collisions, s.contact_steps, s.crashed_robots}) d.i64(v);
  d.u64(s.leader_crashed ? 1 : 0);
  d.u64(r.observations.size());
  for (float v : r.observations) d.f32(v);
  d.i64(trace.robots);
  d.i64(trace.leader_id);
  d.u64(trace.samples.size());
  for (const TraceSample& t : trace.samples) {
    d.f64(t.t_s);
    d.i64(t.robot);
    for (const Vec3* v : {&t.p_W, &t.v_W}) {
      d.f64(v->x);
      d.f64(v->y);
      d.f64(v->z);
    }
    d.u64((t.is_leader ? 1 : 0) | (t.crashed ? 2 : 0));
    d.f64(t.tracking_error_m);
  }
  return d.value();
}

std::uint64_t elementary_functions_digest() {
  Digest d;
  for (int i = 0; i < kProbeArguments; ++i) {
    d.f64(det::sin(-200.0 + 400.0 * i / kProbeArguments));
    d.f64(det::log(std::ldexp(1.0 + (i % 1024) / 1024.0, i / 1024 - 4)));
  }
  return d.value();
}

Calibration compute_calibration() {
  const auto t0 = std::chrono::steady_clock::now();
  FlightTrace trace;
  const FlightResult r = simulate_flight(calibration_spec(), &trace);
  Calibration c;
  // Both: a different sin or log shows even where the short flight happens to hide it.
  Digest d;
  d.u64(flight_digest(r, trace));
  d.u64(elementary_functions_digest());
  c.digest = d.value();
  c.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return c;
}

const Calibration& calibration() {
  static const Calibration c = compute_calibration();
  return c;
}

}  // namespace privflock
