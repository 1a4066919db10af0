// Reference trajectories and the leader's look-ahead tracker (worker/trajectory.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "worker/trajectory.hpp"

namespace privflock {
namespace {

// Reference curves: line y = 0, sine y = 5 sin(x/10), chevron through its corners.
TEST(Trajectory, ReferencePoints) {
  const TrajectoryShape shape;
  EXPECT_EQ(reference_y(TrajectoryKind::line, shape, 123.0), 0.0);
  EXPECT_NEAR(reference_y(TrajectoryKind::sine, shape, 5.0 * std::numbers::pi), 5.0, 1e-12);
  EXPECT_NEAR(reference_y(TrajectoryKind::sine, shape, 15.0 * std::numbers::pi), -5.0, 1e-12);
  EXPECT_NEAR(reference_y(TrajectoryKind::chevron, shape, 0.0), 0.0, 1e-12);
  EXPECT_NEAR(reference_y(TrajectoryKind::chevron, shape, 15.0), -5.0, 1e-12);
  EXPECT_NEAR(reference_y(TrajectoryKind::chevron, shape, 30.0), 0.0, 1e-12);
  EXPECT_NEAR(reference_y(TrajectoryKind::chevron, shape, 45.0), 5.0, 1e-12);
  EXPECT_NEAR(reference_y(TrajectoryKind::chevron, shape, 60.0), 0.0, 1e-12);
  EXPECT_NEAR(reference_y(TrajectoryKind::chevron, shape, 75.0), -5.0, 1e-12);
  EXPECT_NEAR(reference_y(TrajectoryKind::chevron, shape, 7.5), -2.5, 1e-12);
}

// Chevron corners: (0,0), (P/4,-W), (3P/4,W), (P,0), then the next period.
TEST(Trajectory, ChevronCorners) {
  const TrajectoryShape shape;
  EXPECT_EQ(chevron_vertex(shape, 0), (Vec3{0, 0, 0}));
  EXPECT_EQ(chevron_vertex(shape, 1), (Vec3{15, -5, 0}));
  EXPECT_EQ(chevron_vertex(shape, 2), (Vec3{45, 5, 0}));
  EXPECT_EQ(chevron_vertex(shape, 3), (Vec3{60, 0, 0}));
  EXPECT_EQ(chevron_vertex(shape, 4), (Vec3{75, -5, 0}));
  EXPECT_EQ(chevron_vertex(shape, 6), (Vec3{120, 0, 0}));
}

// Line: target 0.5 m ahead in x on the anchored axis; error is the 3-D distance to it.
TEST(Trajectory, LineLookAheadAndError) {
  LeaderTracker t(TrajectoryKind::line, TrajectoryShape{});
  t.anchor({1, 2, 3});
  const LeaderTracker::Tick k = t.tick({11, 5, 7});
  EXPECT_NEAR(k.target_W.x, 11.5, 1e-12);
  EXPECT_NEAR(k.target_W.y, 2.0, 1e-12);
  EXPECT_NEAR(k.target_W.z, 3.0, 1e-12);
  EXPECT_NEAR(k.tracking_error_m, 5.0, 1e-12);  // sqrt(3^2 + 4^2)
}

// Sine: target on the curve at x + lookahead; error |y - A sin(x / R)|, z ignored.
TEST(Trajectory, SineLookAheadAndError) {
  LeaderTracker t(TrajectoryKind::sine, TrajectoryShape{});
  t.anchor({0, 0, 2});
  const LeaderTracker::Tick k = t.tick({4, 1, 9});
  EXPECT_NEAR(k.target_W.x, 4.5, 1e-12);
  EXPECT_NEAR(k.target_W.y, 5 * std::sin(0.45), 1e-12);
  EXPECT_NEAR(k.target_W.z, 2.0, 1e-12);
  EXPECT_NEAR(k.tracking_error_m, std::fabs(1 - 5 * std::sin(0.4)), 1e-12);
  EXPECT_NEAR(t.tracking_error({4, 1, 9}), k.tracking_error_m, 0.0);
}

// Chevron: the tracker turns the corner when the look-ahead passes a leg's end.
TEST(Trajectory, ChevronTurnsAtCorners) {
  const TrajectoryShape shape;
  LeaderTracker t(TrajectoryKind::chevron, shape);
  t.anchor({0, 0, 0});
  // On the first leg: target on that leg, half a metre further.
  const LeaderTracker::Tick a = t.tick({3, -1, 0});
  EXPECT_EQ(t.segment(), 0);
  EXPECT_NEAR(reference_y(TrajectoryKind::chevron, shape, a.target_W.x), a.target_W.y, 1e-9);
  EXPECT_NEAR(a.tracking_error_m, 0.0, 1e-6);  // (3,-1) lies on the leg (sqrt cancellation)
  // Near the first corner: the next tick moves to the second leg.
  const LeaderTracker::Tick b = t.tick({14.9, -4.96, 0});
  EXPECT_EQ(t.segment(), 1);
  EXPECT_GT(b.target_W.x, 15.0);
  EXPECT_NEAR(reference_y(TrajectoryKind::chevron, shape, b.target_W.x), b.target_W.y, 1e-9);
  // Re-anchoring rewinds.
  t.anchor({100, 0, 0});
  EXPECT_EQ(t.segment(), 0);
}

}  // namespace
}  // namespace privflock
