// Whole flights (worker/simulator.hpp): schedule, determinism, flocking
// quality, and errors as values.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "common/chromosome.hpp"
#include "worker/simulator.hpp"

namespace privflock {
namespace {

FlightSpec hand_tuned_spec(TrajectoryKind kind = TrajectoryKind::sine, std::uint64_t seed = 11) {
  FlightSpec spec;
  spec.flight.trajectory = kind;
  spec.genes = hand_tuned_genes(0.0, 0.0);
  spec.seed = seed;
  return spec;
}

// A shorter flight for the tests that do not need the full three minutes.
FlightSpec quick_spec(std::uint64_t seed = 11) {
  FlightSpec spec = hand_tuned_spec(TrajectoryKind::sine, seed);
  spec.flight.flocking_s = 30.0;
  spec.flight.settle_s = 10.0;
  return spec;
}

bool same_stats(const FlightStats& a, const FlightStats& b) {
  return std::memcmp(&a, &b, sizeof(FlightStats)) == 0;
}

// The default schedule: S = 241 observation samples and 1201 metric samples,
// inclusive of the cut-off and the end.
TEST(Simulator, DefaultScheduleCounts) {
  const FlightSchedule s = make_schedule(hand_tuned_spec());
  EXPECT_EQ(s.climb_steps, 720);
  EXPECT_EQ(s.flocking_start_step, 1440);
  EXPECT_EQ(s.end_step, 1440 + 180 * 240);
  EXPECT_EQ(s.metric_start_step, 1440 + 60 * 240);
  EXPECT_EQ(s.control_stride, 12);
  EXPECT_EQ(s.sample_stride, 24);
  EXPECT_EQ(s.observation_stride, 120);
  EXPECT_EQ(s.observation_samples, 241);
  EXPECT_EQ(s.metric_samples, 1201);
  EXPECT_EQ(s.trace_samples, 1861);
}

// A full default hand-tuned flight on every trajectory keeps the flock together:
// connected, collision-free, aligned, the leader on its trajectory.
TEST(Simulator, HandTunedFlightFlocks) {
  for (TrajectoryKind kind :
       {TrajectoryKind::line, TrajectoryKind::sine, TrajectoryKind::chevron}) {
    const FlightResult r = simulate_flight(hand_tuned_spec(kind));
    ASSERT_EQ(r.status, FlightStatus::ok) << r.error;
    SCOPED_TRACE(to_string(kind));
    EXPECT_EQ(r.robots, 9);
    EXPECT_EQ(r.leader_id, 4);
    EXPECT_EQ(r.observation_samples, 241);
    EXPECT_EQ(r.observations.size(), 241u * 9u * 3u);
    const FlightStats& s = r.stats;
    EXPECT_EQ(s.collisions, 0);
    EXPECT_GE(s.connected_fraction, 0.95);
    EXPECT_GT(s.min_separation_m, 1.0);
    EXPECT_GT(s.alignment_mean, 0.9);
    EXPECT_GT(s.speed_mean_mps, 0.5);
    EXPECT_LT(s.speed_mean_mps, 2.0);
    EXPECT_LT(s.tracking_error_mean_m, 1.0);
    EXPECT_TRUE(std::isfinite(s.spacing_var_mean));
  }
}

// A flight is a pure function of its spec: every observation float and every
// statistic is bit-identical on a re-run (with noise on, so the RNG is exercised).
TEST(Simulator, SameSpecIsBitIdentical) {
  FlightSpec spec = quick_spec();
  spec.flight.noise.observation_std_m = 0.05;
  spec.flight.noise.actuation_std_mps = 0.05;
  const FlightResult a = simulate_flight(spec);
  const FlightResult b = simulate_flight(spec);
  ASSERT_EQ(a.status, FlightStatus::ok) << a.error;
  ASSERT_EQ(a.observations.size(), b.observations.size());
  EXPECT_EQ(std::memcmp(a.observations.data(), b.observations.data(),
                        a.observations.size() * sizeof(float)),
            0);
  EXPECT_TRUE(same_stats(a.stats, b.stats));
  EXPECT_EQ(a.leader_id, b.leader_id);
}

// Different seeds give different flights (altitudes and initial velocities differ).
TEST(Simulator, DifferentSeedsDiffer) {
  const FlightResult a = simulate_flight(quick_spec(1));
  const FlightResult b = simulate_flight(quick_spec(2));
  ASSERT_EQ(a.status, FlightStatus::ok);
  ASSERT_EQ(b.status, FlightStatus::ok);
  ASSERT_EQ(a.observations.size(), b.observations.size());
  EXPECT_NE(std::memcmp(a.observations.data(), b.observations.data(),
                        a.observations.size() * sizeof(float)),
            0);
  EXPECT_FALSE(same_stats(a.stats, b.stats));
}

// The trace covers the whole flight at sample_hz and agrees with the observations.
TEST(Simulator, TraceMatchesObservations) {
  const FlightSpec spec = quick_spec();
  const FlightSchedule sched = make_schedule(spec);
  FlightTrace trace;
  const FlightResult r = simulate_flight(spec, &trace);
  ASSERT_EQ(r.status, FlightStatus::ok);
  const int n = spec.flight.robots;
  ASSERT_EQ(trace.samples.size(), static_cast<std::size_t>(sched.trace_samples) * n);
  EXPECT_EQ(trace.leader_id, r.leader_id);
  // The first observation sample is the trace sample at the cut-off.
  const long k = sched.metric_start_step / sched.sample_stride;
  for (int i = 0; i < n; ++i) {
    const TraceSample& row = trace.samples[static_cast<std::size_t>(k * n + i)];
    EXPECT_EQ(row.robot, i);
    EXPECT_NEAR(row.t_s, sched.time_s(sched.metric_start_step), 1e-9);
    EXPECT_EQ(static_cast<float>(row.p_W.x), r.observations[static_cast<std::size_t>(3 * i)]);
    EXPECT_EQ(static_cast<float>(row.p_W.z), r.observations[static_cast<std::size_t>(3 * i + 2)]);
    EXPECT_EQ(row.is_leader, i == r.leader_id);
  }
  // A traced flight equals an untraced one.
  const FlightResult plain = simulate_flight(spec);
  EXPECT_TRUE(same_stats(plain.stats, r.stats));
}

// Bad specs give an error result naming the problem, never a crash or exception.
TEST(Simulator, BadSpecIsAnErrorResult) {
  FlightSpec one = quick_spec();
  one.flight.robots = 1;
  FlightSpec rate = quick_spec();
  rate.observation_hz = 7.0;  // 240 / 7 is not a whole number of steps
  FlightSpec nan_gene = quick_spec();
  nan_gene.genes.coh_weight = std::numeric_limits<double>::quiet_NaN();
  FlightSpec nan_rate = quick_spec();
  nan_rate.flight.physics_hz = std::numeric_limits<double>::quiet_NaN();
  struct Case {
    const FlightSpec* spec;
    const char* mentions;
  };
  for (const Case& c : {Case{&one, "robots"}, Case{&rate, "observation_hz"},
                        Case{&nan_gene, "coh_weight"}, Case{&nan_rate, "physics_hz"}}) {
    FlightResult r;
    EXPECT_NO_THROW(r = simulate_flight(*c.spec));
    EXPECT_EQ(r.status, FlightStatus::error);
    EXPECT_NE(r.error.find(c.mentions), std::string::npos) << r.error;
    EXPECT_TRUE(r.observations.empty());
  }
}

// A spec that passes validation but is numerically unstable (drag 100/s at
// 10 Hz physics: v -> -9 v per step) ends as "diverged at t=... (robot i)".
TEST(Simulator, DivergingFlightIsAnErrorResult) {
  FlightSpec spec = quick_spec();
  spec.flight.physics_hz = 10.0;
  spec.flight.control_hz = 10.0;
  spec.flight.sample_hz = 10.0;
  spec.flight.robot.drag_per_s = 100.0;
  FlightResult r;
  EXPECT_NO_THROW(r = simulate_flight(spec));
  ASSERT_EQ(r.status, FlightStatus::error);
  EXPECT_EQ(r.error.rfind("diverged at t=", 0), 0u) << r.error;
  EXPECT_NE(r.error.find("(robot "), std::string::npos) << r.error;
  EXPECT_TRUE(r.observations.empty());
}

// A robot commanded a constant velocity reaches it: during the random-velocity
// phase every robot's velocity converges to its (clamped) command.
TEST(Simulator, RobotsReachCommandedVelocity) {
  FlightSpec spec = quick_spec();
  spec.flight.random_velocity_s = 10.0;
  spec.flight.min_altitude_m = 20.0;  // far from the ground and from each other's wake
  spec.flight.max_altitude_m = 40.0;
  FlightTrace trace;
  ASSERT_EQ(simulate_flight(spec, &trace).status, FlightStatus::ok);
  const FlightSchedule sched = make_schedule(spec);
  const long k = sched.flocking_start_step / sched.sample_stride - 1;  // just before flocking
  const long k_prev = k - 10;                                          // one second earlier
  const int n = spec.flight.robots;
  for (int i = 0; i < n; ++i) {
    const Vec3 v = trace.samples[static_cast<std::size_t>(k * n + i)].v_W;
    const Vec3 before = trace.samples[static_cast<std::size_t>(k_prev * n + i)].v_W;
    EXPECT_LT(norm(v - before), 1e-6) << "robot " << i;  // converged
    EXPECT_LE(std::fabs(v.x), spec.flight.random_velocity_mps + 1e-9);
  }
}

}  // namespace
}  // namespace privflock
