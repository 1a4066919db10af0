// The Bullet world of one flight: a static ground plane (z = 0), gravity
// -9.81 m/s² along z, and one sphere rigid body per robot. Deterministic set-up
// (docs/design.md "Determinism"): a fresh world per flight, deactivation
// disabled, deterministic overlapping pairs, fixed steps, single thread.
//
// Robots do not rotate (angular factor 0): they are point masses with a
// collision radius, frictionless and without restitution. Robot-ground pairs are skipped in the
// narrow phase while the robot is well above the ground (an exact shortcut: such a pair has no
// contact points), which keeps a flying flock's step cost near that of the
// robots alone.
#pragma once

#include <memory>
#include <span>
#include <vector>

#include "common/config.hpp"
#include "worker/robot_model.hpp"
#include "worker/vec3.hpp"

namespace privflock {

class PhysicsWorld {
 public:
  // One robot per initial position (centre, metres). physics_hz sets the step
  // length and the height above which robot-ground pairs are skipped.
  PhysicsWorld(const RobotModel& robot, std::span<const Vec3> initial_positions, double physics_hz);
  ~PhysicsWorld();
  PhysicsWorld(const PhysicsWorld&) = delete;
  PhysicsWorld& operator=(const PhysicsWorld&) = delete;

  int robots() const;

  // p[i], v[i] = centre position (m) and linear velocity (m/s) of robot i.
  void read_state(std::span<Vec3> p, std::span<Vec3> v) const;
  void set_velocity(int i, const Vec3& v_W);
  // Adds a force (N) for the next step only (each step clears forces).
  void apply_force(int i, const Vec3& f_W);

  // One fixed step of 1 / physics_hz; then updates the contact bookkeeping.
  void step();

  // Robot-robot contact onsets since construction: a pair starts a contact
  // when its manifold first holds a penetrating point (distance <= 0) and
  // ends when the manifold holds no points at all (hysteresis, so one long
  // contact counts once).
  int contact_onsets() const { return onsets_; }
  // Pairs currently in contact.
  int contacts_now() const { return static_cast<int>(active_.size()); }

 private:
  struct Impl;
  void update_contacts();
  std::size_t pair_index(int a, int b) const;

  std::unique_ptr<Impl> impl_;
  double dt_s_;
  long step_ = 0;
  int onsets_ = 0;
  std::vector<long> pair_seen_step_;  // per pair (a < b): last step seen touching, -1 never
  std::vector<std::size_t> active_;   // pairs in contact
  std::vector<std::size_t> active_next_;
};

}  // namespace privflock
