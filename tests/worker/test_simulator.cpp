// Whole flights (worker/simulator.hpp): schedule, determinism, flocking
// quality, and errors as values.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "common/chromosome.hpp"
#include "common/objective.hpp"
#include "common/wire.hpp"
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

// Bit-identical statistics (compared in their wire form: struct padding aside).
bool same_stats(const FlightStats& a, const FlightStats& b) {
  FlightResult ra, rb;
  ra.stats = a;
  rb.stats = b;
  const auto wa = to_idl(ra).stats(), wb = to_idl(rb).stats();
  return wa.size() == wb.size() && std::memcmp(wa.data(), wb.data(), wa.size() * sizeof(double)) == 0;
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
    EXPECT_EQ(r.leader_id, 1);  // the diamond's centre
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

// The free-flight shortcut is exact: every trajectory, with noise, flown with
// and without it gives bit-identical stats and observations.
TEST(Simulator, FreeFlightShortcutIsExact) {
  for (TrajectoryKind kind : {TrajectoryKind::line, TrajectoryKind::sine, TrajectoryKind::chevron}) {
    FlightSpec spec = quick_spec(31);
    spec.flight.trajectory = kind;
    spec.genes = hand_tuned_genes(0.4, -0.3);
    spec.flight.noise.actuation_std_mps = 0.05;
    SimulatorOptions bullet;
    bullet.always_bullet = true;
    const FlightResult a = simulate_flight(spec);
    const FlightResult b = simulate_flight(spec, nullptr, bullet);
    ASSERT_EQ(a.status, FlightStatus::ok) << a.error;
    ASSERT_EQ(a.observations.size(), b.observations.size());
    EXPECT_EQ(std::memcmp(a.observations.data(), b.observations.data(), a.observations.size() * sizeof(float)), 0)
        << to_string(kind);
    EXPECT_TRUE(same_stats(a.stats, b.stats)) << to_string(kind);
  }
}

// A controller that collapses the flock: cohesion far above separation, a
// short separation cut-off.
Genes collapsing_genes() {
  Genes g = hand_tuned_genes(0.0, 0.0);
  g.sep_weight = 0.5;
  g.sep_cutoff_m = 1.0;
  g.coh_weight = 1.5;
  g.coh_radius_m = 20.0;
  g.leader_sep_weight = 0.0;
  g.leader_coh_weight = 2.0;
  return g;
}

// The shortcut stays exact when robots touch again and again (elastic
// contacts, manifolds made and dropped) and when they crash, fall and come to
// rest: bit-identical to Bullet every step.
TEST(Simulator, FreeFlightShortcutIsExactThroughContacts) {
  for (ContactModel contact : {ContactModel::elastic, ContactModel::crash}) {
    FlightSpec spec = quick_spec(5);
    spec.genes = collapsing_genes();
    spec.flight.contact = contact;
    SimulatorOptions bullet;
    bullet.always_bullet = true;
    const FlightResult a = simulate_flight(spec);
    const FlightResult b = simulate_flight(spec, nullptr, bullet);
    ASSERT_EQ(a.status, FlightStatus::ok) << a.error;
    ASSERT_GT(a.stats.contact_steps, 5) << "the controller was meant to make robots touch";
    EXPECT_EQ(std::memcmp(a.observations.data(), b.observations.data(), a.observations.size() * sizeof(float)), 0)
        << to_string(contact);
    EXPECT_TRUE(same_stats(a.stats, b.stats)) << to_string(contact);
  }
}

// The hand-tuned controller never crashes: every trajectory, several seeds and
// leader positions, not a single touching step.
TEST(Simulator, HandTunedControllerNeverCrashes) {
  for (TrajectoryKind kind : {TrajectoryKind::line, TrajectoryKind::sine, TrajectoryKind::chevron}) {
    for (std::uint64_t seed : {1, 2, 3, 4}) {
      FlightSpec spec = hand_tuned_spec(kind, seed);
      spec.genes = hand_tuned_genes(0.25 * static_cast<double>(seed) - 0.5, 0.5 - 0.25 * static_cast<double>(seed));
      const FlightResult r = simulate_flight(spec);
      ASSERT_EQ(r.status, FlightStatus::ok) << r.error;
      EXPECT_EQ(r.stats.crashed_robots, 0) << to_string(kind) << " seed " << seed;
      EXPECT_EQ(r.stats.contact_steps, 0) << to_string(kind) << " seed " << seed;
      EXPECT_EQ(r.stats.first_crash_s, -1.0);
    }
  }
}

// Two robots flown into each other both fall: they crash at the same step,
// drop to the ground and lie there, and the trace marks them crashed from then on.
TEST(Simulator, RobotsFlownIntoEachOtherBothFall) {
  FlightSpec spec = quick_spec(3);
  spec.flight.robots = 2;
  spec.genes = collapsing_genes();
  FlightTrace trace;
  const FlightResult r = simulate_flight(spec, &trace);
  ASSERT_EQ(r.status, FlightStatus::ok) << r.error;
  EXPECT_EQ(r.stats.crashed_robots, 2);
  EXPECT_TRUE(r.stats.leader_crashed);
  EXPECT_GT(r.stats.first_crash_s, spec.flight.climb_s);
  EXPECT_GT(r.stats.contact_steps, 0);
  const double radius = spec.flight.robot.radius_m;
  bool seen_crash = false;
  for (const TraceSample& t : trace.samples) {
    if (t.t_s + 1e-9 < r.stats.first_crash_s) {
      EXPECT_FALSE(t.crashed) << t.t_s;
    }
    seen_crash |= t.crashed;
  }
  EXPECT_TRUE(seen_crash);
  for (std::size_t k = trace.samples.size() - 2; k < trace.samples.size(); ++k) {
    const TraceSample& last = trace.samples[k];
    EXPECT_TRUE(last.crashed);
    EXPECT_NEAR(last.p_W.z, radius, 0.01) << "robot " << last.robot << " is not lying on the ground";
    EXPECT_EQ(norm(last.v_W), 0.0);
  }
}

// A controller that collapses the flock crashes it and scores F > κ; the same
// flight with elastic contacts (nobody falls) scores better.
TEST(Simulator, CollapsingFlockCrashesAndScoresWorse) {
  for (TrajectoryKind kind : {TrajectoryKind::line, TrajectoryKind::sine, TrajectoryKind::chevron}) {
    FlightSpec spec = quick_spec(8);
    spec.flight.trajectory = kind;
    spec.genes = collapsing_genes();
    const FlightResult crash = simulate_flight(spec);
    spec.flight.contact = ContactModel::elastic;
    const FlightResult elastic = simulate_flight(spec);
    ASSERT_EQ(crash.status, FlightStatus::ok) << crash.error;
    ASSERT_EQ(elastic.status, FlightStatus::ok) << elastic.error;
    const ObjectiveConfig objective;
    SCOPED_TRACE(to_string(kind));
    EXPECT_GE(crash.stats.crashed_robots, 2);
    EXPECT_EQ(elastic.stats.crashed_robots, 0);
    EXPECT_GT(elastic.stats.contact_steps, 0);
    EXPECT_GT(flocking_loss(crash.stats, objective), objective.kappa);
    EXPECT_GT(flocking_loss(crash.stats, objective), flocking_loss(elastic.stats, objective));
  }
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
// 10 Hz physics: v -> -9 v per step) ends as "diverged at t=... (robot i)"
// (elastic contacts: under the crash model the oscillating robots hit the
// ground and come to rest before they diverge).
TEST(Simulator, DivergingFlightIsAnErrorResult) {
  FlightSpec spec = quick_spec();
  spec.flight.contact = ContactModel::elastic;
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
