// The velocity-tracking robot model (worker/robot_model.hpp).
#include <gtest/gtest.h>

#include <cmath>

#include "worker/robot_model.hpp"

namespace privflock {
namespace {

// Hovering at the commanded velocity needs exactly gravity compensation (drag fed forward).
TEST(RobotModel, SteadyStateIsGravityCompensationOnly) {
  const RobotModel m;
  const Vec3 v{1.0, -0.5, 0.2};
  const Vec3 f = velocity_tracking_force(m, v, v);
  EXPECT_NEAR(f.x, 0.0, 1e-15);
  EXPECT_NEAR(f.y, 0.0, 1e-15);
  EXPECT_NEAR(f.z, m.mass_kg * kGravityMps2, 1e-12);
}

// Without the feed-forward, drag is a plain disturbance: -c m v at v = v_cmd.
TEST(RobotModel, DragWithoutFeedforward) {
  RobotModel m;
  m.drag_feedforward = false;
  const Vec3 f = velocity_tracking_force(m, {2, 0, 0}, {2, 0, 0});
  EXPECT_NEAR(f.x, -m.drag_per_s * m.mass_kg * 2.0, 1e-12);
}

// Horizontal and vertical accelerations are clamped separately.
TEST(RobotModel, AccelerationClamps) {
  RobotModel m;
  m.drag_per_s = 0.0;
  const Vec3 f = velocity_tracking_force(m, {100, 100, -100}, {0, 0, 0});
  EXPECT_NEAR(std::hypot(f.x, f.y), m.mass_kg * m.max_accel_mps2, 1e-9);
  EXPECT_NEAR(f.x, f.y, 1e-12);
  EXPECT_NEAR(f.z, m.mass_kg * (kGravityMps2 - m.max_vertical_accel_mps2), 1e-12);
}

// Commands are clamped to the speed limit in magnitude, direction kept.
TEST(RobotModel, SpeedClamp) {
  const Vec3 c = clamp_speed({6, 8, 0}, 5.0);
  EXPECT_NEAR(c.x, 3.0, 1e-12);
  EXPECT_NEAR(c.y, 4.0, 1e-12);
  EXPECT_EQ(clamp_speed({1, 1, 1}, 5.0), (Vec3{1, 1, 1}));
}

}  // namespace
}  // namespace privflock
