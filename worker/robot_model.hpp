// The velocity-tracking quadcopter stand-in (docs/design.md "Flight model"): the
// force that makes a robot follow a commanded velocity.
#pragma once

#include <algorithm>
#include <cmath>

#include "common/config.hpp"
#include "worker/vec3.hpp"

namespace privflock {

inline constexpr double kGravityMps2 = 9.81;

// A robot faster than this factor times max_speed_mps has diverged (the
// simulator ends the flight); physics bounds use it as the largest speed.
inline constexpr double kDivergenceSpeedFactor = 10.0;

// v_cmd clamped to max_speed_mps in magnitude.
inline Vec3 clamp_speed(const Vec3& v_cmd, double max_speed_mps) {
  const double n2 = norm2(v_cmd);
  if (n2 > max_speed_mps * max_speed_mps) return v_cmd * (max_speed_mps / std::sqrt(n2));
  return v_cmd;
}

// The force (N) on a robot moving at v (m/s) that commands v_cmd (m/s):
//   a = k (v_cmd − v) [+ c v_cmd when drag_feedforward], its horizontal part
//       clamped to max_accel_mps2, its vertical part to ±max_vertical_accel_mps2;
//   F = m a + m g ẑ (gravity compensation) − c m v (linear drag).
// With the feed-forward the steady state is v = v_cmd exactly; without it,
// v = k / (k + c) v_cmd.
// (Inline: it runs once per robot per physics step.)
inline Vec3 velocity_tracking_force(const RobotModel& m, const Vec3& v_cmd, const Vec3& v) {
  Vec3 a = (v_cmd - v) * m.velocity_gain_per_s;
  if (m.drag_feedforward) a += v_cmd * m.drag_per_s;
  const double h2 = a.x * a.x + a.y * a.y;
  if (h2 > m.max_accel_mps2 * m.max_accel_mps2) {
    const double s = m.max_accel_mps2 / std::sqrt(h2);
    a.x *= s;
    a.y *= s;
  }
  a.z = std::clamp(a.z, -m.max_vertical_accel_mps2, m.max_vertical_accel_mps2);
  a.z += kGravityMps2;
  return (a - v * m.drag_per_s) * m.mass_kg;
}

}  // namespace privflock
