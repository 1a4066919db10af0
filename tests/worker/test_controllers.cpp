// Reynolds and leader controllers (worker/controllers.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "common/rng.hpp"
#include "tests/worker/reynolds_params.hpp"
#include "worker/controllers.hpp"

namespace privflock {
namespace {

ReynoldsParams params(double cutoff = 3.0, double radius = 20.0) { return test_reynolds_params(cutoff, radius, radius); }

void expect_near(const Vec3& a, const Vec3& b, double tol = 1e-12) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}

// A robot with no neighbour inside the cut-off gets no separation.
TEST(Controllers, LoneRobotHasZeroSeparation) {
  const std::vector<Vec3> alone{{0, 0, 3}};
  EXPECT_EQ(separation_term(alone, 0, params()), Vec3{});
  const std::vector<Vec3> far{{0, 0, 3}, {10, 0, 3}, {0, -7, 3}};
  EXPECT_EQ(separation_term(far, 0, params(3.0)), Vec3{});
}

// Two robots closer than the cut-off are pushed directly apart at pos2v_scale.
TEST(Controllers, CloseRobotsPushApart) {
  const std::vector<Vec3> p{{0, 0, 3}, {1, 0, 3}};
  expect_near(separation_term(p, 0, params()), {-0.5, 0, 0});
  expect_near(separation_term(p, 1, params()), {0.5, 0, 0});
  // At or beyond the cut-off: nothing (the reference's strict 0 < d < cut-off).
  const std::vector<Vec3> edge{{0, 0, 3}, {3, 0, 3}};
  EXPECT_EQ(separation_term(edge, 0, params(3.0)), Vec3{});
}

// Separation averages the unit vectors away from every close neighbour.
TEST(Controllers, SeparationAveragesUnitVectors) {
  const std::vector<Vec3> p{{0, 0, 0}, {1, 0, 0}, {0, 2, 0}};
  const double s = 0.5 / std::sqrt(2.0);
  expect_near(separation_term(p, 0, params()), {-s, -s, 0});
}

// Alignment of identical velocities returns that velocity unchanged.
TEST(Controllers, AlignmentOfIdenticalVelocitiesIsUnchanged) {
  const std::vector<Vec3> p{{0, 0, 3}, {2, 0, 3}, {0, 2, 3}, {5, 5, 4}};
  const std::vector<Vec3> v(4, Vec3{0.75, -0.5, 0.25});
  for (int i = 0; i < 4; ++i) expect_near(alignment_term(p, v, i, params()), v[0]);
}

// Alignment counts the robot's own velocity twice (neighbours incl. self, plus self).
TEST(Controllers, AlignmentWeightsSelfTwiceLikeTheReference) {
  const std::vector<Vec3> p{{0, 0, 0}, {1, 0, 0}};
  const std::vector<Vec3> v{{3, 0, 0}, {0, 3, 0}};
  expect_near(alignment_term(p, v, 0, params()), {2, 1, 0});
  // A neighbour outside the radius is ignored: the robot keeps its velocity.
  expect_near(alignment_term(p, v, 0, params(3.0, 0.5)), {3, 0, 0});
}

// Cohesion points from the robot at the centroid of its neighbourhood, at pos2v_scale.
TEST(Controllers, CohesionPointsAtCentroid) {
  const std::vector<Vec3> p{{0, 0, 0}, {2, 0, 0}, {0, 2, 0}, {2, 2, 0}};
  const double s = 0.5 / std::sqrt(2.0);
  expect_near(cohesion_term(p, 0, params()), {s, s, 0});
  // Alone: no cohesion.
  const std::vector<Vec3> one{{1, 2, 3}};
  EXPECT_EQ(cohesion_term(one, 0, params()), Vec3{});
}

// The leader steers at omega towards its target; zero weights drop the Reynolds terms.
TEST(Controllers, LeaderPursuesTargetAtOmega) {
  const std::vector<Vec3> p{{0, 0, 3}, {1, 0, 3}};
  const std::vector<Vec3> v{{0, 0, 0}, {1, 1, 1}};
  ReynoldsParams none = params();
  none.sep_weight = none.ali_weight = none.coh_weight = 0.0;
  expect_near(leader_command(p, v, 0, none, {0, 4, 3}, 1.5), {0, 1.5, 0});
}

// The all-robots pass equals the per-robot functions bit for bit.
TEST(Controllers, BatchEqualsPerRobotBitForBit) {
  Rng rng(42);
  const int n = 17;
  std::vector<Vec3> p(n), v(n), cmd(n);
  for (int i = 0; i < n; ++i) {
    p[i] = {rng.uniform(-6, 6), rng.uniform(-6, 6), rng.uniform(1, 5)};
    v[i] = {rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)};
  }
  const ReynoldsParams f = params(3.0, 5.0);
  ReynoldsParams l = params(2.0, 4.0);
  l.sep_weight = 0.3;
  l.ali_weight = 0.0;
  const int leader = 5;
  const Vec3 target{10, 1, 3};
  FlockController ctl(f, l, 1.1);
  ctl.commands(p, v, leader, target, cmd);
  for (int i = 0; i < n; ++i) {
    const Vec3 want =
        i == leader ? leader_command(p, v, i, l, target, 1.1) : follower_command(p, v, i, f);
    EXPECT_EQ(std::memcmp(&want, &cmd[i], sizeof(Vec3)), 0) << "robot " << i;
  }
}

}  // namespace
}  // namespace privflock
