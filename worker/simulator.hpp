// One flight, simulated: the worker's unit of work (docs/design.md "Flight model").
//
// Timeline (all times from the start of the flight, in whole physics steps of
// 1 / physics_hz; durations are rounded to the nearest step):
//   [0, T_c)            climb: robot i commands v = (0, 0, (h_i - z_0) / climb_s), h_i uniform
//                       in [min_altitude_m, max_altitude_m], starting on the ground
//   [T_c, T_f)          random velocity: robot i commands a constant v_i, uniform in
//                       [-random_velocity_mps, random_velocity_mps]^3
//   [T_f, T_e]          flocking: controllers tick at control_hz from T_f; the leader's
//                       trajectory is anchored at its position at T_f
// with T_c = climb_s, T_f = T_c + random_velocity_s, T_e = T_f + flocking_s.
//
// Sample times (state after the physics step that ends at that time):
//   metrics:      t_k = T_f + settle_s + k / sample_hz,
//                 k = 0 .. floor((flocking_s - settle_s) * sample_hz)
//   observations: t_k = T_f + settle_s + k / observation_hz,
//                 k = 0 .. floor((flocking_s - settle_s) * observation_hz)
// both inclusive at both ends, so with the defaults (180 s, 60 s, 10 Hz, 2 Hz)
// there are 1201 metric samples and S = 241 observation samples. When a sample
// and a controller tick fall on the same step, the sample is taken first (the
// leader's tracking error is the one its tick would report, as in the reference).
//
// Robot model: each physics step, the force of robot_model.hpp towards the
// latest command (velocity tracking with clamped acceleration, gravity
// compensation, linear drag); commands are clamped to max_speed_mps.
//
// Noise (off by default; seeded from the flight seed): at each controller tick
// every robot's position is perturbed once (N(0, observation_std_m) per axis)
// and all controllers see the same perturbed positions; each robot's command
// gets N(0, actuation_std_mps) per axis before clamping. Metrics, observations
// and the trace use true positions.
#pragma once

#include <vector>

#include "common/flight.hpp"
#include "worker/neighbour_grid.hpp"
#include "worker/robot_model.hpp"
#include "worker/vec3.hpp"

namespace privflock {

// Step counts and sample counts of a flight, a function of its spec alone.
struct FlightSchedule {
  double physics_hz = 0;
  long climb_steps = 0;          // T_c in steps
  long flocking_start_step = 0;  // T_f in steps
  long end_step = 0;             // T_e in steps
  long metric_start_step = 0;    // T_f + settle_s, in steps
  long control_stride = 0;       // physics steps per controller tick
  long sample_stride = 0;        // physics steps per metric / trace sample
  long observation_stride = 0;   // physics steps per observation sample
  int metric_samples = 0;        // M
  int observation_samples = 0;   // S
  int trace_samples = 0;         // samples in a FlightTrace: t = k / sample_hz, 0 .. T_e

  double time_s(long step) const { return static_cast<double>(step) / physics_hz; }
};

// The schedule of `spec`; throws ConfigError (naming the field) when a rate
// does not divide physics_hz, a duration is negative, or a count is absurd.
FlightSchedule make_schedule(const FlightSpec& spec);

// One row of a full-rate trace.
struct TraceSample {
  double t_s = 0;  // time from the start of the flight
  int robot = 0;
  Vec3 p_W;  // centre position (m)
  Vec3 v_W;  // linear velocity (m/s)
  bool is_leader = false;
  bool crashed = false;         // crashed at or before this sample (contact model crash)
  double tracking_error_m = 0;  // leader during flocking only; 0 otherwise
};

// Optional full-rate record of a flight: every robot at every sample_hz
// sample from t = 0 to the end, ordered by time then robot.
struct FlightTrace {
  int robots = 0;
  int leader_id = -1;
  std::vector<TraceSample> samples;
};

// Simulates one flight. Never throws: an invalid spec, a numerical blow-up
// ("diverged at t=12.3 s (robot 4): ...") or any internal failure gives
// status == error with a message. The result (everything but wall_time_s) is a
// pure function of the spec. When `trace` is given it is overwritten.
// Thread-safe: flights share no state (one Bullet world per call).
struct SimulatorOptions {
  bool always_bullet = false;  // hand every physics step to Bullet (no free-flight shortcut): tests and benchmarks
  // The neighbourhood loops' path (controllers, metrics, the free-flight
  // bound): all_pairs is the reference the cell lists are tested against.
  NeighbourSearch neighbours = NeighbourSearch::automatic;
};
FlightResult simulate_flight(const FlightSpec& spec, FlightTrace* trace = nullptr, const SimulatorOptions& options = {});

// Divergence thresholds: a robot faster than kDivergenceSpeedFactor
// (robot_model.hpp) times max_speed_mps, farther than kDivergenceDistanceM
// from the origin on any axis, or with a non-finite state ends the flight
// with an error.
inline constexpr double kDivergenceDistanceM = 1e6;

}  // namespace privflock
