// The calibration digest (worker/calibration.hpp): the reference flight is a
// real flight with every part exercised, its digest is a function of the
// flight alone, moves with any bit of it, and is the same on every CPU.
#include "worker/calibration.hpp"

#include <bit>
#include <cmath>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

namespace privflock {
namespace {

// The reference flight climbs, flies random velocities, flocks along the sine
// with noise, touches (Bullet's contact path, crashes) and yields metrics and
// observations.
TEST(Calibration, ReferenceFlightExercisesEveryPart) {
  const FlightSpec spec = calibration_spec();
  EXPECT_EQ(spec.flight.trajectory, TrajectoryKind::sine);
  EXPECT_GT(spec.flight.noise.observation_std_m, 0);
  EXPECT_GT(spec.flight.noise.actuation_std_mps, 0);
  EXPECT_GT(spec.flight.climb_s, 0);
  EXPECT_GT(spec.flight.random_velocity_s, 0);
  FlightTrace trace;
  const FlightResult r = simulate_flight(spec, &trace);
  ASSERT_EQ(r.status, FlightStatus::ok) << r.error;
  EXPECT_GT(r.stats.contact_steps, 0) << "no contact: Bullet's contact path untested";
  EXPECT_GT(r.stats.crashed_robots, 0);
  EXPECT_LT(r.stats.crashed_robots, spec.flight.robots / 2) << "most robots must still flock";
  EXPECT_GT(r.stats.tracking_error_mean_m, 0);
  EXPECT_GT(r.stats.alignment_mean, 0);
  EXPECT_GT(r.observation_samples, 0);
  EXPECT_EQ(r.observations.size(), static_cast<std::size_t>(r.observation_samples * spec.flight.robots * 3));
  EXPECT_EQ(trace.samples.size(), static_cast<std::size_t>(make_schedule(spec).trace_samples * spec.flight.robots));
}

// Same digest every time, from any thread, and never 0 (the wire's "none").
TEST(Calibration, DigestIsAFunctionOfTheFlight) {
  const Calibration a = compute_calibration();
  EXPECT_NE(a.digest, 0u);
  EXPECT_EQ(compute_calibration().digest, a.digest);
  EXPECT_EQ(calibration().digest, a.digest);
  EXPECT_EQ(&calibration(), &calibration()) << "computed once";
  std::vector<std::uint64_t> seen(4);
  {
    std::vector<std::jthread> threads;
    for (std::size_t i = 0; i < seen.size(); ++i)
      threads.emplace_back([&seen, i] { seen[i] = compute_calibration().digest; });
  }
  for (std::uint64_t d : seen) EXPECT_EQ(d, a.digest);
  EXPECT_EQ(digest_hex(0x0123456789abcdefull), "0123456789abcdef");
  EXPECT_EQ(digest_hex(1), "0000000000000001");
}

// One bit of any part of the flight changes the digest.
TEST(Calibration, DigestMovesWithAnyBit) {
  FlightTrace trace;
  const FlightResult r = simulate_flight(calibration_spec(), &trace);
  const std::uint64_t d = flight_digest(r, trace);
  auto flipped = [](double v) { return std::bit_cast<double>(std::bit_cast<std::uint64_t>(v) ^ 1u); };
  {
    FlightTrace t = trace;
    t.samples[t.samples.size() / 2].p_W.y = flipped(t.samples[t.samples.size() / 2].p_W.y);
    EXPECT_NE(flight_digest(r, t), d) << "trace position";
  }
  {
    FlightTrace t = trace;
    t.samples.back().v_W.z = flipped(t.samples.back().v_W.z);
    EXPECT_NE(flight_digest(r, t), d) << "trace velocity";
  }
  {
    FlightResult x = r;
    x.observations[7] = std::nextafter(x.observations[7], 1e9f);
    EXPECT_NE(flight_digest(x, trace), d) << "observation";
  }
  {
    FlightResult x = r;
    x.stats.spacing_var = flipped(x.stats.spacing_var);
    EXPECT_NE(flight_digest(x, trace), d) << "statistic";
  }
  {
    FlightResult x = r;
    x.wall_time_s += 1;
    EXPECT_EQ(flight_digest(x, trace), d) << "wall time is not part of the flight";
  }
  FlightSpec other = calibration_spec();
  ++other.seed;
  FlightTrace t2;
  const FlightResult r2 = simulate_flight(other, &t2);
  EXPECT_NE(flight_digest(r2, t2), d) << "another seed";
}

// The digest itself, pinned. Flights use no CPU-dependent library function
// (common/det_math.hpp), so this holds on every x86-64 CPU and for both
// PRIVFLOCK_ARCH builds. If a change alters flights on purpose, update it:
// workers of the old build will then be refused by coordinators of the new one
// (and the other way round), as they must be.
TEST(Calibration, DigestIsPinned) {
  EXPECT_EQ(digest_hex(compute_calibration().digest), "066840eee9941db3");
}

}  // namespace
}  // namespace privflock
