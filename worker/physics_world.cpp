#include "worker/physics_world.hpp"

#include <BulletCollision/CollisionDispatch/btSimulationIslandManager.h>
#include <btBulletDynamicsCommon.h>

#include <algorithm>
#include <cmath>
#include <mutex>

namespace privflock {

namespace {

constexpr int kGroundIndex = -2;  // user index of the ground; robots use their index

// A dispatcher that knows the height above which robot-ground pairs cannot touch.
class RobotDispatcher : public btCollisionDispatcher {
 public:
  RobotDispatcher(btCollisionConfiguration* cfg, double skip_above_z)
      : btCollisionDispatcher(cfg), skip_above_z_(skip_above_z) {}
  double skip_above_z() const { return skip_above_z_; }

 private:
  double skip_above_z_;
};

// Skips the narrow phase for a robot well above the ground, freeing any
// algorithm (and manifold) left from when it was near; otherwise Bullet's default.
void near_callback(btBroadphasePair& pair, btCollisionDispatcher& dispatcher,
                   const btDispatcherInfo& info) {
  auto* o0 = static_cast<btCollisionObject*>(pair.m_pProxy0->m_clientObject);
  auto* o1 = static_cast<btCollisionObject*>(pair.m_pProxy1->m_clientObject);
  const btCollisionObject* robot = nullptr;
  if (o0->getUserIndex() == kGroundIndex) robot = o1;
  if (o1->getUserIndex() == kGroundIndex) robot = o0;
  if (robot != nullptr) {
    const auto& rd = static_cast<const RobotDispatcher&>(dispatcher);
    if (robot->getWorldTransform().getOrigin().z() > rd.skip_above_z()) {
      if (pair.m_algorithm != nullptr) {
        pair.m_algorithm->~btCollisionAlgorithm();
        dispatcher.freeCollisionAlgorithm(pair.m_algorithm);
        pair.m_algorithm = nullptr;
      }
      return;
    }
  }
  btCollisionDispatcher::defaultNearCallback(pair, dispatcher, info);
}

btVector3 bt(const Vec3& v) { return {v.x, v.y, v.z}; }

// Debian builds Bullet with its profiler on: every internal zone reads the
// clock. Replace the zone hooks with no-ops once per process (they only feed
// Bullet's own profiling reports, never the simulation).
void no_profile_enter(const char*) {}
void no_profile_leave() {}
void disable_bullet_profiler() {
  static std::once_flag once;
  std::call_once(once, [] {
    btSetCustomEnterProfileZoneFunc(&no_profile_enter);
    btSetCustomLeaveProfileZoneFunc(&no_profile_leave);
  });
}

// A dynamics world for bodies that never rotate (angular factor 0, so their
// angular velocity stays exactly zero and their basis the identity) and never
// use CCD or damping. It replaces Bullet's per-body transform integration,
// which spends most of a step on quaternion algebra that leaves the rotation
// unchanged, with the translation alone: x += v dt, the same arithmetic Bullet
// applies to the origin. Everything else (collision detection, contact
// solving, velocity integration in the solver) is Bullet's own.
class TranslationalWorld : public btDiscreteDynamicsWorld {
 public:
  using btDiscreteDynamicsWorld::btDiscreteDynamicsWorld;

 protected:
  // Bullet: damping (zero here), then the predicted (interpolation) transform.
  void predictUnconstraintMotion(btScalar dt) override {
    for (int i = 0; i < m_nonStaticRigidBodies.size(); ++i) {
      btRigidBody* body = m_nonStaticRigidBodies[i];
      if (body->isStaticOrKinematicObject()) continue;
      btTransform& predicted = body->getInterpolationWorldTransform();
      predicted.setBasis(body->getWorldTransform().getBasis());
      predicted.setOrigin(body->getWorldTransform().getOrigin() + body->getLinearVelocity() * dt);
    }
  }

  // The solver visits manifolds in the dispatcher's order, which records when
  // each pair's bounding boxes began to overlap (a broadphase history that
  // free-flight steps skip). Sorting them by their robots' indices first makes
  // a step's result a function of the bodies' state alone.
  void calculateSimulationIslands() override {
    btDispatcher* d = getDispatcher();
    const int n = d->getNumManifolds();
    if (n > 1) {
      btPersistentManifold** m = d->getInternalManifoldPointer();
      auto key = [](const btPersistentManifold* mf) {
        const int a = mf->getBody0()->getUserIndex(), b = mf->getBody1()->getUserIndex();
        return std::pair(std::min(a, b), std::max(a, b));
      };
      std::sort(m, m + n, [&](const btPersistentManifold* x, const btPersistentManifold* y) { return key(x) < key(y); });
      for (int i = 0; i < n; ++i) m[i]->m_index1a = i;
    }
    btDiscreteDynamicsWorld::calculateSimulationIslands();
  }

  // Bullet only builds predictive contacts for CCD, which is off.
  void createPredictiveContacts(btScalar) override {
    for (int i = 0; i < m_nonStaticRigidBodies.size(); ++i)
      m_nonStaticRigidBodies[i]->setHitFraction(1.0);
  }

  // Bullet: proceedToTransform(predictIntegratedTransform(dt)); the inertia
  // tensor update inside it is skipped because the basis never changes.
  void integrateTransforms(btScalar dt) override {
    for (int i = 0; i < m_nonStaticRigidBodies.size(); ++i) {
      btRigidBody* body = m_nonStaticRigidBodies[i];
      body->setHitFraction(1.0);
      if (!body->isActive() || body->isStaticOrKinematicObject()) continue;
      btTransform next = body->getWorldTransform();
      next.setOrigin(next.getOrigin() + body->getLinearVelocity() * dt);
      body->setInterpolationWorldTransform(next);
      body->setInterpolationLinearVelocity(body->getLinearVelocity());
      body->setInterpolationAngularVelocity(body->getAngularVelocity());
      body->setWorldTransform(next);
    }
  }
};

// Bullet's default pools (4096 manifolds and algorithms) cost more to set up
// than a small flock ever uses; size them to the flock (Bullet falls back to the
// heap if a pool runs out).
btDefaultCollisionConstructionInfo pool_sizes(int robots) {
  btDefaultCollisionConstructionInfo info;
  info.m_defaultMaxPersistentManifoldPoolSize = 4 * robots + 64;
  info.m_defaultMaxCollisionAlgorithmPoolSize = 4 * robots + 64;
  return info;
}

}  // namespace

struct PhysicsWorld::Impl {
  btDefaultCollisionConfiguration config;
  RobotDispatcher dispatcher;
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  TranslationalWorld world;
  btSphereShape sphere;
  btStaticPlaneShape plane;
  std::unique_ptr<btRigidBody> ground;
  std::vector<std::unique_ptr<btRigidBody>> bodies;

  Impl(int robots, double radius, double skip_above_z)
      : config(pool_sizes(robots)),
        dispatcher(&config, skip_above_z),
        world(&dispatcher, &broadphase, &solver, &config),
        sphere(radius),
        plane(btVector3(0, 0, 1), 0) {}

  ~Impl() {
    for (auto it = bodies.rbegin(); it != bodies.rend(); ++it) world.removeRigidBody(it->get());
    if (ground) world.removeRigidBody(ground.get());
  }
};

// How far beyond touching a possible contact hands the step to Bullet (m);
// well above Bullet's contact breaking threshold (0.02 m).
constexpr double kContactMarginM = 0.1;

PhysicsWorld::PhysicsWorld(const RobotModel& robot, std::span<const Vec3> initial_positions,
                           double physics_hz)
    : dt_s_(1.0 / physics_hz),
      radius_m_(robot.radius_m),
      // |F/m + g| of a flying robot is at most the clamped command plus drag; a
      // falling one's is gravity plus drag; drag at most at the divergence speed.
      max_accel_mps2_(1.5 * (std::max(std::hypot(robot.max_accel_mps2, robot.max_vertical_accel_mps2), kGravityMps2) +
                             robot.drag_per_s * kDivergenceSpeedFactor * robot.max_speed_mps)) {
  disable_bullet_profiler();
  // A robot cannot reach the ground within a few steps from above this height.
  const double reach_m = std::max(0.25, 4.0 * robot.max_speed_mps * dt_s_);
  impl_ = std::make_unique<Impl>(static_cast<int>(initial_positions.size()), robot.radius_m,
                                 robot.radius_m + reach_m);
  TranslationalWorld& w = impl_->world;
  impl_->dispatcher.setNearCallback(&near_callback);
  w.setGravity(btVector3(0, 0, -kGravityMps2));
  w.getDispatchInfo().m_deterministicOverlappingPairs = true;
  w.getDispatchInfo().m_useContinuous = false;  // no CCD
  w.setForceUpdateAllAabbs(false);              // robots never sleep; the ground never moves
  w.getSolverInfo().m_solverMode &= ~SOLVER_RANDMIZE_ORDER;
  w.getSimulationIslandManager()->setSplitIslands(false);  // one solver batch per step

  {
    btRigidBody::btRigidBodyConstructionInfo info(0.0, nullptr, &impl_->plane);
    impl_->ground = std::make_unique<btRigidBody>(info);
    impl_->ground->setUserIndex(kGroundIndex);
    w.addRigidBody(impl_->ground.get());
  }
  btVector3 inertia(0, 0, 0);
  impl_->sphere.calculateLocalInertia(robot.mass_kg, inertia);
  const int n = static_cast<int>(initial_positions.size());
  impl_->bodies.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    btRigidBody::btRigidBodyConstructionInfo info(robot.mass_kg, nullptr, &impl_->sphere, inertia);
    info.m_startWorldTransform.setIdentity();
    info.m_startWorldTransform.setOrigin(bt(initial_positions[i]));
    info.m_restitution = 0.0;
    info.m_friction = 0.0;  // a hovering robot does not grip what it touches
    auto body = std::make_unique<btRigidBody>(info);
    body->setUserIndex(i);
    body->setAngularFactor(0.0);
    body->setFlags(body->getFlags() & ~BT_ENABLE_GYROSCOPIC_FORCE_IMPLICIT_BODY);  // no rotation
    body->setActivationState(DISABLE_DEACTIVATION);
    w.addRigidBody(body.get());
    impl_->bodies.push_back(std::move(body));
  }
  pair_seen_step_.assign(
      static_cast<std::size_t>(n) * static_cast<std::size_t>(n > 0 ? n - 1 : 0) / 2, -2);
  active_.reserve(64);
  active_next_.reserve(64);
}

PhysicsWorld::~PhysicsWorld() = default;

int PhysicsWorld::robots() const { return static_cast<int>(impl_->bodies.size()); }

void PhysicsWorld::read_state(std::span<Vec3> p, std::span<Vec3> v) const {
  const auto& bodies = impl_->bodies;
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    const btVector3& pos = bodies[i]->getWorldTransform().getOrigin();
    const btVector3& vel = bodies[i]->getLinearVelocity();
    p[i] = {pos.x(), pos.y(), pos.z()};
    v[i] = {vel.x(), vel.y(), vel.z()};
  }
}

void PhysicsWorld::set_velocity(int i, const Vec3& v_W) {
  impl_->bodies[static_cast<std::size_t>(i)]->setLinearVelocity(bt(v_W));
  free_steps_left_ = 0;  // the bound no longer holds
}

void PhysicsWorld::rest(int i, const Vec3& p_W) {
  btRigidBody* b = impl_->bodies[static_cast<std::size_t>(i)].get();
  if (b->isStaticObject()) return;
  impl_->world.removeRigidBody(b);
  b->getWorldTransform().setOrigin(bt(p_W));
  b->setMassProps(0.0, btVector3(0, 0, 0));
  b->setLinearVelocity(btVector3(0, 0, 0));
  b->clearForces();
  b->setCollisionFlags(b->getCollisionFlags() | btCollisionObject::CF_STATIC_OBJECT);
  impl_->world.addRigidBody(b);
  free_steps_left_ = 0;
}

bool PhysicsWorld::resting(int i) const { return impl_->bodies[static_cast<std::size_t>(i)]->isStaticObject(); }

void PhysicsWorld::apply_force(int i, const Vec3& f_W) {
  impl_->bodies[static_cast<std::size_t>(i)]->applyCentralForce(bt(f_W));
}

void PhysicsWorld::step() {
  if (always_bullet_ || contact_possible()) {
    impl_->world.stepSimulation(dt_s_, 0, dt_s_);
    ++bullet_steps_;
    ++step_;
    update_contacts();
    return;
  }
  free_flight_step();
  ++step_;
  active_.clear();  // no pair is near: Bullet would have dropped every contact
  touching_.clear();
  contact_points_ = false;
}

// Bullet's step for a body without contacts: applyGravity adds m g (m = 1 /
// inverse mass, as btRigidBody::setGravity computes it) to the accumulated
// force; the solver's external impulse is force * inverse mass * dt; the new
// velocity is (velocity + zero contact impulse) + that; the origin moves by
// velocity * dt (TranslationalWorld); forces are cleared.
void PhysicsWorld::free_flight_step() {
  const btVector3 no_contact_impulse(0, 0, 0);
  for (auto& body : impl_->bodies) {
    btRigidBody& b = *body;
    if (b.isStaticObject()) continue;
    const btScalar inv_mass = b.getInvMass();
    const btVector3 force = b.getTotalForce() + b.getGravity() * (btScalar(1.0) / inv_mass) * b.getLinearFactor();
    const btVector3 v = (b.getLinearVelocity() + no_contact_impulse) + force * inv_mass * dt_s_;
    b.setLinearVelocity(v);
    btTransform& t = b.getWorldTransform();
    t.setOrigin(t.getOrigin() + v * dt_s_);
    b.clearForces();
  }
}

namespace {

// The shortest time in which a gap (m) can close at a closing speed (m/s) that
// may grow with an acceleration (m/s²).
double time_to_close(double gap, double speed, double accel) {
  if (gap <= 0) return 0.0;
  if (accel <= 0) return speed > 0 ? gap / speed : INFINITY;
  return (std::sqrt(speed * speed + 2.0 * accel * gap) - speed) / accel;
}

// Below this many robots the all-pairs bound is as cheap as binning them.
constexpr int kGridMinRobots = 24;

}  // namespace

// Contact is impossible while every gap (pair: centre distance - 2 r; ground:
// altitude - r, less the margin) exceeds what the bodies can close: speed t +
// acceleration t² / 2 each. The check runs again only when the closest gap
// could have closed.
bool PhysicsWorld::contact_possible() {
  if (free_steps_left_ > 0) {
    --free_steps_left_;
    return false;
  }
  if (contact_points_) return true;  // Bullet holds contacts from the last step: it keeps the step
  const bool grid = search_ == NeighbourSearch::grid ||
                    (search_ == NeighbourSearch::automatic && robots() >= kGridMinRobots);
  double min_t = grid ? earliest_contact_grid() : INFINITY;
  if (!grid || std::isnan(min_t)) min_t = earliest_contact_all_pairs();
  // One step is taken now: free for the whole of it only if no gap closes within it.
  const double steps = min_t / dt_s_;
  if (!(steps > 2.0)) return true;
  free_steps_left_ = steps > 1e6 ? 1000000 : static_cast<long>(steps) - 2;
  return false;
}

double PhysicsWorld::earliest_contact_all_pairs() const {
  const auto& bodies = impl_->bodies;
  const std::size_t n = bodies.size();
  double min_t = INFINITY;  // earliest time any gap could close (s)
  for (std::size_t i = 0; i < n; ++i) {
    const btRigidBody& a = *bodies[i];
    const bool a_static = a.isStaticObject();
    const btVector3& pa = a.getWorldTransform().getOrigin();
    const double va = a.getLinearVelocity().length();
    const double aa = a_static ? 0.0 : max_accel_mps2_;
    if (!a_static)
      min_t = std::min(min_t, time_to_close(pa.z() - radius_m_ - kContactMarginM, std::fabs(a.getLinearVelocity().z()), aa));
    for (std::size_t j = i + 1; j < n; ++j) {
      const btRigidBody& b = *bodies[j];
      if (a_static && b.isStaticObject()) continue;
      const double gap = (b.getWorldTransform().getOrigin() - pa).length() - 2.0 * radius_m_ - kContactMarginM;
      const double ab = b.isStaticObject() ? 0.0 : max_accel_mps2_;
      min_t = std::min(min_t, time_to_close(gap, va + b.getLinearVelocity().length(), aa + ab));
    }
  }
  return min_t;
}

// The same minimum over the same terms (each pair i < j computed exactly as
// above; a minimum does not depend on the order), visiting for each robot the
// cells ring by ring until no robot beyond can close its gap sooner than the
// earliest time so far: beyond ring k a robot is more than ring_gap(k) away,
// no faster than the fastest robot and accelerating at most max_accel_mps2_.
double PhysicsWorld::earliest_contact_grid() {
  const auto& bodies = impl_->bodies;
  const std::size_t n = bodies.size();
  // The terms, computed exactly as earliest_contact_all_pairs does.
  auto ground_time = [&](std::size_t i) {
    const btRigidBody& a = *bodies[i];
    return time_to_close(a.getWorldTransform().getOrigin().z() - radius_m_ - kContactMarginM,
                         std::fabs(a.getLinearVelocity().z()), max_accel_mps2_);
  };
  auto pair_time = [&](std::size_t i, std::size_t j, double va, double vb) {  // i < j, not both static
    const btRigidBody& a = *bodies[i];
    const btRigidBody& b = *bodies[j];
    const double gap =
        (b.getWorldTransform().getOrigin() - a.getWorldTransform().getOrigin()).length() - 2.0 * radius_m_ - kContactMarginM;
    const double aa = a.isStaticObject() ? 0.0 : max_accel_mps2_;
    const double ab = b.isStaticObject() ? 0.0 : max_accel_mps2_;
    return time_to_close(gap, va + vb, aa + ab);
  };
  auto decides = [&](double t) { return !(t / dt_s_ > 2.0); };  // contact_possible's test: true whatever comes after
  // The term that decided the last check, first: a contact possible then often still is.
  if (hint_a_ >= 0 && static_cast<std::size_t>(hint_a_) < n) {
    const auto a = static_cast<std::size_t>(hint_a_);
    double t = INFINITY;
    if (hint_b_ < 0) {
      if (!bodies[a]->isStaticObject()) t = ground_time(a);
    } else if (static_cast<std::size_t>(hint_b_) < n) {
      const auto b = static_cast<std::size_t>(hint_b_);
      if (!(bodies[a]->isStaticObject() && bodies[b]->isStaticObject()))
        t = pair_time(a, b, bodies[a]->getLinearVelocity().length(), bodies[b]->getLinearVelocity().length());
    }
    if (decides(t)) return t;
  }
  hint_a_ = hint_b_ = -1;
  positions_.resize(n);
  speeds_.resize(n);
  double min_t = INFINITY;
  double v_max = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const btRigidBody& a = *bodies[i];
    const btVector3& pa = a.getWorldTransform().getOrigin();
    positions_[i] = {pa.x(), pa.y(), pa.z()};
    speeds_[i] = a.getLinearVelocity().length();
    v_max = std::max(v_max, speeds_[i]);
    if (a.isStaticObject()) continue;
    min_t = std::min(min_t, ground_time(i));
    if (decides(min_t)) {
      hint_a_ = static_cast<int>(i);
      return min_t;
    }
  }
  if (!grid_.build(positions_, 2.0 * radius_m_ + kContactMarginM, static_cast<int>(n))) return NAN;
  auto visit = [&](std::size_t i, int ring) {
    const bool a_static = bodies[i]->isStaticObject();
    const double va = speeds_[i];
    const double aa = a_static ? 0.0 : max_accel_mps2_;
    // A pair whose centres are farther apart than `reach` cannot close its gap
    // before min_t (now, so neither later): skipped without its square root.
    const double t = min_t;
    const double reach = (2.0 * radius_m_ + kContactMarginM + (va + v_max) * t + 0.5 * (aa + max_accel_mps2_) * t * t) *
                         (1.0 + 1e-9);
    const double reach2 = std::isfinite(reach) ? reach * reach : INFINITY;
    const Vec3& qa = positions_[i];
    grid_.for_ring(grid_.member_cell(static_cast<int>(i)), ring, [&](int jj) {
      const auto j = static_cast<std::size_t>(jj);
      if (j <= i || norm2(positions_[j] - qa) > reach2) return;
      if (a_static && bodies[j]->isStaticObject()) return;
      const double tij = pair_time(i, j, va, speeds_[j]);
      if (tij < min_t) {
        min_t = tij;
        hint_a_ = static_cast<int>(i), hint_b_ = jj;
      }
    });
  };
  // The soonest robot i can close a gap with a robot beyond ring k (the
  // margin on the distance dwarfs the rounding of either time).
  auto beyond = [&](std::size_t i, int k) {
    const double aa = bodies[i]->isStaticObject() ? 0.0 : max_accel_mps2_;
    const double gap = grid_.ring_gap(k) * (1.0 - 1e-9) - 2.0 * radius_m_ - kContactMarginM;
    return time_to_close(gap, speeds_[i] + v_max, aa + max_accel_mps2_);
  };
  // The 3x3x3 blocks first, so that the earliest time is near its final
  // value before the wider searches it bounds.
  for (std::size_t i = 0; i < n; ++i) {
    visit(i, 0);
    visit(i, 1);
    if (decides(min_t)) return min_t;
  }
  for (std::size_t i = 0; i < n; ++i) {
    const int last = grid_.last_ring(grid_.member_cell(static_cast<int>(i)));
    for (int k = 2; k <= last && !(beyond(i, k - 1) > min_t); ++k) visit(i, k);
    if (decides(min_t)) return min_t;
  }
  hint_a_ = hint_b_ = -1;  // not decided: no hint
  return min_t;
}

std::size_t PhysicsWorld::pair_index(int a, int b) const {
  if (a > b) std::swap(a, b);
  const auto n = static_cast<std::size_t>(robots());
  const auto ua = static_cast<std::size_t>(a);
  const auto ub = static_cast<std::size_t>(b);
  return ua * n - ua * (ua + 1) / 2 + (ub - ua - 1);
}

void PhysicsWorld::update_contacts() {
  btCollisionDispatcher& d = impl_->dispatcher;
  active_next_.clear();
  touching_.clear();
  contact_points_ = false;
  const int manifolds = d.getNumManifolds();
  for (int m = 0; m < manifolds; ++m) {
    const btPersistentManifold* mf = d.getManifoldByIndexInternal(m);
    const int points = mf->getNumContacts();
    if (points == 0) continue;
    contact_points_ = true;
    const int a = mf->getBody0()->getUserIndex();
    const int b = mf->getBody1()->getUserIndex();
    if (a < 0 || b < 0 || a == b) continue;
    double closest = INFINITY;
    for (int k = 0; k < points; ++k) closest = std::min(closest, mf->getContactPoint(k).getDistance());
    if (closest <= kTouchToleranceM) touching_.emplace_back(std::min(a, b), std::max(a, b));
    const std::size_t idx = pair_index(a, b);
    long& seen = pair_seen_step_[idx];
    if (seen == step_) continue;  // already handled this step
    if (seen != step_ - 1) {      // not in contact before: needs a penetrating point
      if (!(closest <= 0.0)) continue;
      ++onsets_;
    }
    seen = step_;
    active_next_.push_back(idx);
  }
  active_.swap(active_next_);
  std::sort(touching_.begin(), touching_.end());
}

}  // namespace privflock
