// The Bullet world of one flight: a static ground plane (z = 0), gravity
// -9.81 m/s² along z, and one sphere rigid body per robot. Deterministic set-up
// (docs/design.md "Determinism"): a fresh world per flight, deactivation
// disabled, deterministic overlapping pairs, fixed steps, single thread.
//
// Robots do not rotate (angular factor 0): they are point masses with a
// collision radius, frictionless and without restitution.
//
// Free flight: Bullet's work only matters where something can touch. While
// no robot can come within a contact margin of another robot or of the
// ground during the next steps (a bound from the robots' speeds and the
// largest possible acceleration), step() integrates the robots itself with
// the arithmetic Bullet's step applies to a body without contacts
// (semi-implicit Euler: v += (F + m g) / m dt, x += v dt), bit for bit; near
// a possible contact it hands the step to Bullet. Results are identical with
// and without this shortcut (a test pins it). Robot-ground pairs are also
// skipped in Bullet's narrow phase while a robot is well above the ground.
#pragma once

#include <memory>
#include <span>
#include <utility>
#include <vector>

#include "common/config.hpp"
#include "worker/neighbour_grid.hpp"
#include "worker/robot_model.hpp"
#include "worker/vec3.hpp"

namespace privflock {

// Spheres closer than this beyond touching count as touching (m).
inline constexpr double kTouchToleranceM = 0.005;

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

  // One fixed step of 1 / physics_hz (free flight or Bullet, see above); then
  // updates the contact bookkeeping.
  void step();

  // Makes robot i a static body at p_W, velocity zero: a crashed robot lying
  // on the ground. Others still collide with it.
  void rest(int i, const Vec3& p_W);
  bool resting(int i) const;

  // Robot pairs (a < b), sorted, whose spheres touch after the last step: a
  // contact point at distance <= kTouchToleranceM. Empty after a free-flight step.
  const std::vector<std::pair<int, int>>& touching_pairs() const { return touching_; }

  // Steps Bullet took (the rest were free flight).
  long bullet_steps() const { return bullet_steps_; }
  // Steps ahead that the last bound showed to be contact-free.
  long free_steps_ahead() const { return free_steps_left_; }
  // true: every step goes to Bullet (the reference for the shortcut's test).
  void set_always_bullet(bool on) { always_bullet_ = on; }
  // How the free-flight bound finds the closest pairs: all pairs, or the
  // cells around each robot (the same bound, bit for bit, so the same steps
  // go to Bullet).
  void set_neighbour_search(NeighbourSearch s) { search_ = s; }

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

  // Whether a contact is possible within the next step; refreshes the bound
  // on how many more steps are surely contact-free.
  bool contact_possible();
  // The earliest time any gap could close (s), over every robot pair and
  // robot-ground gap. The grid version may stop early once the time is at
  // most two steps (then only that matters), or return INFINITY when a
  // position is not finite and the caller must use the all-pairs one.
  double earliest_contact_all_pairs() const;
  double earliest_contact_grid();
  void free_flight_step();

  std::unique_ptr<Impl> impl_;
  double dt_s_;
  double radius_m_;
  double max_accel_mps2_;     // bound on any robot's acceleration (thrust, gravity, drag)
  long step_ = 0;
  long bullet_steps_ = 0;
  long free_steps_left_ = 0;  // steps surely without contact (from the last bound)
  bool always_bullet_ = false;
  NeighbourSearch search_ = NeighbourSearch::automatic;
  NeighbourGrid grid_;
  std::vector<Vec3> positions_;  // grid scratch
  std::vector<double> speeds_;
  int hint_a_ = -1, hint_b_ = -1;  // the term that decided the last grid bound: robot, partner (-1: the ground)
  bool contact_points_ = false;  // some manifold held a contact point after the last step
  std::vector<std::pair<int, int>> touching_;
  int onsets_ = 0;
  std::vector<long> pair_seen_step_;  // per pair (a < b): last step seen touching, -1 never
  std::vector<std::size_t> active_;   // pairs in contact
  std::vector<std::size_t> active_next_;
};

}  // namespace privflock
