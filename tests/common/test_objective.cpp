// The objective: metric vector penalties, F, P and Υ at their boundaries.
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "common/objective.hpp"

using namespace privflock;

// Speed penalty: 0 above target, fixed below the floor, else the shortfall.
TEST(Objective, SpeedPenalty) {
  ObjectiveConfig cfg;
  FlightStats s;
  s.speed_mean_mps = 2.5;
  EXPECT_EQ(metric_vector(s, cfg)[2], 0.0);
  s.speed_mean_mps = 0.05;
  EXPECT_EQ(metric_vector(s, cfg)[2], 4.0);
  s.speed_mean_mps = 1.5;
  EXPECT_DOUBLE_EQ(metric_vector(s, cfg)[2], 0.5);
}

// Spacing penalty: 0 inside (1, 3), distance to the nearer edge outside.
TEST(Objective, SpacingPenalty) {
  ObjectiveConfig cfg;
  FlightStats s;
  s.spacing_mean_m = 2.0;
  EXPECT_EQ(metric_vector(s, cfg)[4], 0.0);
  s.spacing_mean_m = 0.25;
  EXPECT_DOUBLE_EQ(metric_vector(s, cfg)[4], 0.75);
  s.spacing_mean_m = 4.5;
  EXPECT_DOUBLE_EQ(metric_vector(s, cfg)[4], 1.5);
}

// F is the dot product with b; a NaN metric gives +inf, never NaN.
TEST(Objective, FlockingLossIsDotProduct) {
  ObjectiveConfig cfg;
  MetricVector m{1, 0.1, 0, 0.2, 0, 0.3, 10, 0.5, 0.01};
  const double expected = -0.5 * 1 + 5 * 0.1 + 0.5 * 0.2 + 0.5 * 0.3 + 0.0005 * 10 + 1 * 0.5 + 5 * 0.01;
  EXPECT_DOUBLE_EQ(flocking_loss(m, cfg), expected);
  m[3] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(flocking_loss(m, cfg), std::numeric_limits<double>::infinity());
}

// At the schema's bounds (|b_i| = 1e6, γ = 1e-6) F, P and Υ stay finite for metrics up to 1e300.
TEST(Objective, BoundsKeepScoresFinite) {
  ObjectiveConfig cfg;
  cfg.weights.assign(kMetricCount, 1e6);
  cfg.gamma = 1e-6;
  MetricVector m;
  m.fill(1e300);
  const double f = flocking_loss(m, cfg);
  EXPECT_TRUE(std::isfinite(f));
  EXPECT_TRUE(std::isfinite(privacy_loss(0.0, cfg)));
  EXPECT_TRUE(std::isfinite(genetic_loss(-f, privacy_loss(0.0, cfg), cfg)));
}

// P = 1/(CE + γ); γ bounds P above by 1/γ.
TEST(Objective, PrivacyLoss) {
  ObjectiveConfig cfg;
  EXPECT_DOUBLE_EQ(privacy_loss(0.0, cfg), 1.0);
  EXPECT_DOUBLE_EQ(privacy_loss(1.0, cfg), 0.5);
  cfg.gamma = 2.0;
  EXPECT_DOUBLE_EQ(privacy_loss(0.0, cfg), 0.5);
}

// Υ = F at and above κ, the β-blend below it.
TEST(Objective, GeneticLossKappaBoundary) {
  ObjectiveConfig cfg;
  EXPECT_EQ(genetic_loss(1.0, 0.9, cfg), 1.0);
  EXPECT_EQ(genetic_loss(3.0, 0.9, cfg), 3.0);
  EXPECT_DOUBLE_EQ(genetic_loss(0.5, 0.9, cfg), 0.5 * 0.5 + 0.5 * 0.9);
  EXPECT_TRUE(std::isnan(genetic_loss(std::nan(""), 0.1, cfg)) ||
              genetic_loss(std::nan(""), 0.1, cfg) > 1.0);
}
