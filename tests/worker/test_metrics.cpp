// Flocking statistics on hand-built samples (worker/metrics.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "worker/metrics.hpp"

namespace privflock {
namespace {

// A perfectly aligned flock has φa = (|v| / (|v| + ε))², i.e. 1 up to ε.
TEST(Metrics, AlignedFlockHasUnitAlignment) {
  const std::vector<Vec3> v(9, Vec3{2.0, 0.0, 0.0});
  const double want = (2.0 / (2.0 + kAlignmentEpsilon)) * (2.0 / (2.0 + kAlignmentEpsilon));
  EXPECT_NEAR(velocity_correlation(v), want, 1e-12);
  EXPECT_NEAR(velocity_correlation(v), 1.0, 1e-3);
}

// Opposed pairs give φa = -1/(N-1)-ish; two opposite robots give ≈ -1.
TEST(Metrics, OpposedVelocitiesAnticorrelate) {
  const std::vector<Vec3> v{{1, 0, 0}, {-1, 0, 0}};
  EXPECT_NEAR(velocity_correlation(v), -1.0, 3e-3);
  const std::vector<Vec3> w{{1, 0, 0}, {0, 1, 0}};
  EXPECT_NEAR(velocity_correlation(w), 0.0, 1e-15);
}

// Flock speed is the norm of the mean velocity, not the mean speed.
TEST(Metrics, FlockSpeedIsSpeedOfMeanVelocity) {
  const std::vector<Vec3> v{{1, 0, 0}, {-1, 0, 0}, {0, 3, 0}, {0, 3, 0}};
  EXPECT_NEAR(flock_speed(v), 1.5, 1e-15);
}

// Known positions give known nearest-neighbour spacing statistics.
TEST(Metrics, KnownSpacing) {
  const std::vector<Vec3> p{{0, 0, 0}, {1, 0, 0}, {3, 0, 0}};
  std::vector<double> nn(3);
  nearest_neighbour_distances(p, nn);
  EXPECT_EQ(nn, (std::vector<double>{1, 1, 2}));
  const MeanVar mv = mean_var(nn);
  EXPECT_NEAR(mv.mean, 4.0 / 3.0, 1e-15);
  EXPECT_NEAR(mv.var, 2.0 / 9.0, 1e-15);
}

// Crashed robots are as far from the flock as from its nearest flying robot:
// two lying side by side 50 m behind the flock do not look well spaced.
TEST(Metrics, CrashedRobotsSpacingIsToTheFlyingFlock) {
  const std::vector<Vec3> p{{0, 0, 10}, {2, 0, 10}, {-50, 0, 0.25}, {-50.5, 0, 0.25}};
  const std::vector<std::uint8_t> crashed{0, 0, 1, 1};
  std::vector<double> nn(4);
  nearest_flying_distances(p, crashed, nn);
  EXPECT_EQ(nn[0], 2.0);
  EXPECT_EQ(nn[1], 2.0);
  EXPECT_NEAR(nn[2], std::hypot(50.0, 9.75), 1e-12);
  EXPECT_NEAR(nn[3], std::hypot(50.5, 9.75), 1e-12);
  // Nobody flying: the nearest robot of any kind.
  nearest_flying_distances(p, std::vector<std::uint8_t>{1, 1, 1, 1}, nn);
  EXPECT_EQ(nn[0], 2.0);
  EXPECT_EQ(nn[2], 0.5);
  // The accumulator's spacing uses it; min separation stays over all robots.
  MetricsAccumulator acc(4, 10.0, 1);
  acc.add_sample(p, std::vector<Vec3>(4), 0.0, crashed);
  const FlightStats s = acc.stats(0);
  EXPECT_GT(s.spacing_mean_m, 25.0);
  EXPECT_EQ(s.min_separation_m, 0.5);
}

// Connectivity: a chain within range is connected; a gap beyond range splits it.
TEST(Metrics, ProximityConnectivity) {
  std::vector<int> scratch;
  const std::vector<Vec3> chain{{0, 0, 0}, {9, 0, 0}, {18, 0, 0}, {27, 0, 0}};
  EXPECT_TRUE(proximity_connected(chain, 10.0, scratch));
  const std::vector<Vec3> split{{0, 0, 0}, {9, 0, 0}, {20, 0, 0}};
  EXPECT_FALSE(proximity_connected(split, 10.0, scratch));
}

// The accumulator's means/variances over time, min separation and connected share.
TEST(Metrics, AccumulatorOverTime) {
  MetricsAccumulator acc(2, 10.0, 2);
  const std::vector<Vec3> v{{1, 0, 0}, {1, 0, 0}};
  acc.add_sample(std::vector<Vec3>{{0, 0, 0}, {2, 0, 0}}, v, 0.5);
  acc.add_sample(std::vector<Vec3>{{0, 0, 0}, {12, 0, 0}}, v, 1.5);
  const FlightStats s = acc.stats(3);
  EXPECT_EQ(acc.samples(), 2);
  EXPECT_NEAR(s.spacing_mean_m, 7.0, 1e-12);
  EXPECT_NEAR(s.spacing_var, 25.0, 1e-12);
  EXPECT_NEAR(s.spacing_var_mean, 0.0, 1e-12);  // both robots share their NN distance
  EXPECT_NEAR(s.speed_mean_mps, 1.0, 1e-12);
  EXPECT_NEAR(s.speed_var, 0.0, 1e-12);
  EXPECT_NEAR(s.tracking_error_mean_m, 1.0, 1e-12);
  EXPECT_NEAR(s.tracking_error_var, 0.25, 1e-12);
  EXPECT_NEAR(s.alignment_var, 0.0, 1e-12);
  EXPECT_NEAR(s.min_separation_m, 2.0, 1e-12);
  EXPECT_NEAR(s.connected_fraction, 0.5, 1e-12);
  EXPECT_EQ(s.collisions, 3);
}

}  // namespace
}  // namespace privflock
