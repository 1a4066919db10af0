#include "worker/simulator.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <memory>
#include <string>

#include "common/rng.hpp"
#include "worker/controllers.hpp"
#include "worker/formation.hpp"
#include "worker/metrics.hpp"
#include "worker/physics_world.hpp"
#include "worker/robot_model.hpp"
#include "worker/trajectory.hpp"

namespace privflock {

namespace {

// Independent random streams of one flight.
enum Stream : std::uint64_t { kInitStream = 1, kObservationStream = 2, kActuationStream = 3 };

// Caps that keep a single flight's memory bounded (a bad spec must not OOM a worker).
constexpr double kMaxSteps = 4e9;
constexpr double kMaxObservationFloats = 2e8;

std::string format(const char* fmt, double a, double b) {
  char buf[256];
  std::snprintf(buf, sizeof buf, fmt, a, b);
  return buf;
}

long steps_of(double duration_s, double physics_hz) {
  return static_cast<long>(std::llround(duration_s * physics_hz));
}

long stride_of(double rate_hz, double physics_hz, const char* name) {
  if (!(rate_hz > 0.0) || !std::isfinite(rate_hz)) {
    throw ConfigError(std::string(name) + " must be a positive number, got " +
                      std::to_string(rate_hz));
  }
  const double ratio = physics_hz / rate_hz;
  const double k = std::round(ratio);
  if (k < 1.0 || std::fabs(ratio - k) > 1e-9 * ratio) {
    throw ConfigError(std::string(name) +
                      format(" must divide flight.physics_hz (%g Hz) into whole steps, got %g Hz",
                             physics_hz, rate_hz));
  }
  return static_cast<long>(k);
}

int samples_between(long first_step, long last_step, long stride) {
  return first_step > last_step ? 0 : static_cast<int>((last_step - first_step) / stride + 1);
}

void check_genes(const Genes& g) {
  const std::vector<double> v = to_vector(g);
  for (std::size_t k = 0; k < v.size(); ++k) {
    if (!std::isfinite(v[k])) {
      throw ConfigError("genes." + std::string(kGeneSchema[k].name) + " must be finite, got " +
                        std::to_string(v[k]));
    }
  }
  if (!(g.spread > 0.0))
    throw ConfigError("genes.spread must be > 0, got " + std::to_string(g.spread));
  for (std::size_t k = 0; k < v.size(); ++k) {
    const std::string_view name = kGeneSchema[k].name;
    const bool distance = name.ends_with("_m");
    if (distance && v[k] < 0.0) {
      throw ConfigError("genes." + std::string(name) + " must be >= 0, got " +
                        std::to_string(v[k]));
    }
  }
}

Vec3 noise3(Rng& rng, double std) {
  return {rng.normal(0.0, std), rng.normal(0.0, std), rng.normal(0.0, std)};
}

// A robot is airborne once its lowest point is this far above the ground;
// from then on touching the ground crashes it (contact model crash).
constexpr double kAirborneClearanceM = 0.1;

class Flight {
 public:
  Flight(const FlightSpec& spec, const FlightSchedule& sched, FlightResult& result, FlightTrace* trace,
         const SimulatorOptions& options)
      : spec_(spec), f_(spec.flight), sched_(sched), result_(result), trace_(trace), options_(options) {}

  void run();

 private:
  void set_up();
  bool diverged(long step);
  void phase_commands(long step);
  void take_samples(long step);
  void sample_trace(long step, double tracking_error_m, bool flocking);
  void control_tick();
  void apply_forces();
  void record_contacts(long step);
  void crash(int i, long step);

  const FlightSpec& spec_;
  const FlightConfig& f_;
  const FlightSchedule& sched_;
  FlightResult& result_;
  FlightTrace* trace_;
  const SimulatorOptions& options_;
  int n_ = 0;
  int leader_ = -1;
  std::vector<Vec3> start_, climb_cmd_, random_cmd_;
  std::vector<Vec3> p_, v_, p_obs_, cmd_;     // (N): state, observed positions, commands
  std::vector<std::uint8_t> airborne_, crashed_;
  // Controllers see the robots still flying (a crashed robot has left the team).
  std::vector<int> flying_;
  std::vector<Vec3> fp_, fv_, fcmd_;
  int contact_steps_ = 0;
  int crashed_count_ = 0;
  double first_crash_s_ = -1;

  std::unique_ptr<PhysicsWorld> world_;
  std::unique_ptr<LeaderTracker> tracker_;
  std::unique_ptr<FlockController> controller_;
  std::unique_ptr<MetricsAccumulator> metrics_;
  Rng obs_rng_{0}, act_rng_{0};
  long next_metric_ = 0, next_observation_ = 0, next_trace_ = 0, next_control_ = 0;
};

bool Flight::diverged(long step) {
  const double v_max = kDivergenceSpeedFactor * f_.robot.max_speed_mps;
  for (int i = 0; i < n_; ++i) {
    const Vec3& p = p_[i];
    const Vec3& v = v_[i];
    const bool ok = is_finite(p) && is_finite(v) && norm2(v) <= v_max * v_max &&
                    std::fabs(p.x) <= kDivergenceDistanceM &&
                    std::fabs(p.y) <= kDivergenceDistanceM &&
                    std::fabs(p.z) <= kDivergenceDistanceM;
    if (!ok) {
      char buf[256];
      std::snprintf(buf, sizeof buf,
                    "diverged at t=%.1f s (robot %d): position (%g, %g, %g) m, speed %g m/s",
                    sched_.time_s(step), i, p.x, p.y, p.z, norm(v));
      result_.status = FlightStatus::error;
      result_.error = buf;
      return true;
    }
  }
  return false;
}

// The formation, the leader, the random initial conditions (drawn in a fixed
// order from the init stream), the world and the per-flight parts.
void Flight::set_up() {
  n_ = f_.robots;
  const Genes& g = spec_.genes;
  const RobotModel& robot = f_.robot;
  start_ = diamond_formation(n_, f_.lattice_spacing_m * g.spread);
  leader_ = spec_.leader_id >= 0 ? spec_.leader_id : choose_leader(start_, g.leader_x, g.leader_y);
  result_.leader_id = leader_;
  result_.robots = n_;
  if (trace_ != nullptr) {
    trace_->robots = n_;
    trace_->leader_id = leader_;
    trace_->samples.clear();
    trace_->samples.reserve(static_cast<std::size_t>(sched_.trace_samples) * static_cast<std::size_t>(n_));
  }
  for (Vec3& s : start_) s.z = robot.radius_m;  // resting on the ground

  Rng init_rng(derive_seed(spec_.seed, {kInitStream}));
  obs_rng_ = Rng(derive_seed(spec_.seed, {kObservationStream}));
  act_rng_ = Rng(derive_seed(spec_.seed, {kActuationStream}));
  const auto n = static_cast<std::size_t>(n_);
  climb_cmd_.resize(n);
  random_cmd_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double altitude = init_rng.uniform(f_.min_altitude_m, f_.max_altitude_m);
    const double vz = f_.climb_s > 0.0 ? (altitude - start_[i].z) / f_.climb_s : 0.0;
    climb_cmd_[i] = clamp_speed({0.0, 0.0, vz}, robot.max_speed_mps);
  }
  const double vr = f_.random_velocity_mps;
  for (std::size_t i = 0; i < n; ++i) {
    const double x = init_rng.uniform(-vr, vr);
    const double y = init_rng.uniform(-vr, vr);
    const double z = init_rng.uniform(-vr, vr);
    random_cmd_[i] = clamp_speed({x, y, z}, robot.max_speed_mps);
  }

  world_ = std::make_unique<PhysicsWorld>(robot, start_, f_.physics_hz);
  world_->set_always_bullet(options_.always_bullet);
  world_->set_neighbour_search(options_.neighbours);
  tracker_ = std::make_unique<LeaderTracker>(f_.trajectory, f_.trajectory_shape);
  controller_ = std::make_unique<FlockController>(follower_params(g), leader_params(g), g.omega, options_.neighbours);
  metrics_ = std::make_unique<MetricsAccumulator>(n_, f_.sensing_range_m, sched_.metric_samples, kAlignmentEpsilon,
                                                  options_.neighbours);
  result_.observation_samples = sched_.observation_samples;
  result_.observations.clear();
  result_.observations.reserve(static_cast<std::size_t>(sched_.observation_samples) * n * 3);
  p_.assign(n, Vec3{});
  v_.assign(n, Vec3{});
  p_obs_.assign(n, Vec3{});
  cmd_.assign(n, Vec3{});
  airborne_.assign(n, 0);
  crashed_.assign(n, 0);
  fp_.reserve(n);
  fv_.reserve(n);
  fcmd_.reserve(n);
  flying_.reserve(n);
  next_metric_ = next_observation_ = sched_.metric_start_step;
  next_trace_ = 0;
  next_control_ = sched_.flocking_start_step;
}

void Flight::phase_commands(long step) {
  if (step == 0 && sched_.climb_steps > 0) cmd_.assign(climb_cmd_.begin(), climb_cmd_.end());
  if (step == sched_.climb_steps && step < sched_.flocking_start_step)
    cmd_.assign(random_cmd_.begin(), random_cmd_.end());
  if (step == sched_.flocking_start_step) tracker_->anchor(p_[leader_]);
}

// Samples are taken before this step's controller tick; integer step counters
// decide every event (no floating time, no modulo).
void Flight::take_samples(long step) {
  const bool flocking = step >= sched_.flocking_start_step;
  const bool metric_sample = step == next_metric_;
  const bool observation_sample = step == next_observation_;
  const bool trace_sample = trace_ != nullptr && step == next_trace_;
  if (metric_sample) next_metric_ += sched_.sample_stride;
  if (observation_sample) next_observation_ += sched_.observation_stride;
  if (trace_sample) next_trace_ += sched_.sample_stride;
  const double tracking_error =
      (flocking && (metric_sample || trace_sample)) ? tracker_->tracking_error(p_[leader_]) : 0.0;
  if (metric_sample) metrics_->add_sample(p_, v_, tracking_error, crashed_);
  if (observation_sample) {
    for (const Vec3& p : p_) {
      result_.observations.push_back(static_cast<float>(p.x));
      result_.observations.push_back(static_cast<float>(p.y));
      result_.observations.push_back(static_cast<float>(p.z));
    }
  }
  if (trace_sample) sample_trace(step, tracking_error, flocking);
}

// Every robot's position is observed (with noise, if any) and every command
// gets its actuation noise, crashed robots included, so the noise streams do
// not depend on crashes; only flying robots are controlled and seen.
void Flight::control_tick() {
  const double obs_std = f_.noise.observation_std_m;
  const double act_std = f_.noise.actuation_std_mps;
  for (int i = 0; i < n_; ++i) p_obs_[i] = obs_std > 0.0 ? p_[i] + noise3(obs_rng_, obs_std) : p_[i];
  const bool leader_flying = !crashed_[leader_];
  const LeaderTracker::Tick tick = leader_flying ? tracker_->tick(p_obs_[leader_]) : LeaderTracker::Tick{};
  if (crashed_count_ == 0) {
    controller_->commands(p_obs_, v_, leader_, tick.target_W, cmd_);
  } else {
    fp_.clear(), fv_.clear(), flying_.clear();
    int leader = -1;
    for (int i = 0; i < n_; ++i) {
      if (crashed_[i]) continue;
      if (i == leader_) leader = static_cast<int>(flying_.size());
      flying_.push_back(i);
      fp_.push_back(p_obs_[i]);
      fv_.push_back(v_[i]);
    }
    fcmd_.assign(flying_.size(), Vec3{});
    controller_->commands(fp_, fv_, leader, tick.target_W, fcmd_);
    for (std::size_t k = 0; k < flying_.size(); ++k) cmd_[static_cast<std::size_t>(flying_[k])] = fcmd_[k];
  }
  for (Vec3& c : cmd_) {
    if (act_std > 0.0) c += noise3(act_rng_, act_std);
    c = clamp_speed(c, f_.robot.max_speed_mps);
  }
}

// Flying robots track their commands; a crashed one has no thrust (only drag
// acts, and gravity); a resting one is static.
void Flight::apply_forces() {
  const RobotModel& robot = f_.robot;
  for (int i = 0; i < n_; ++i) {
    if (!crashed_[i])
      world_->apply_force(i, velocity_tracking_force(robot, cmd_[i], v_[i]));
    else if (!world_->resting(i))
      world_->apply_force(i, v_[i] * (-robot.drag_per_s * robot.mass_kg));
  }
}

void Flight::crash(int i, long step) {
  if (crashed_[i]) return;
  crashed_[i] = 1;
  ++crashed_count_;
  if (first_crash_s_ < 0) first_crash_s_ = sched_.time_s(step);
}

// Contacts of the step just taken (state p_, v_ after it): a touching pair
// counts a contact step; under contact model crash it crashes both robots, an
// airborne robot touching the ground crashes, and a crashed robot on the
// ground comes to rest.
void Flight::record_contacts(long step) {
  const auto& touching = world_->touching_pairs();
  if (!touching.empty()) ++contact_steps_;
  if (f_.contact != ContactModel::crash) return;
  for (const auto& [a, b] : touching) {
    crash(a, step);
    crash(b, step);
  }
  const double r = f_.robot.radius_m;
  for (int i = 0; i < n_; ++i) {
    const double clearance = p_[i].z - r;
    if (!airborne_[i] && clearance > kAirborneClearanceM) airborne_[i] = 1;
    if (clearance > kTouchToleranceM || world_->resting(i)) continue;
    if (airborne_[i]) crash(i, step);
    if (!crashed_[i]) continue;
    p_[i].z = r;  // lying on the ground
    v_[i] = Vec3{};
    world_->rest(i, p_[i]);
  }
}

void Flight::run() {
  set_up();
  for (long s = 0;; ++s) {
    world_->read_state(p_, v_);
    if (s > 0) record_contacts(s);
    if (diverged(s)) return;
    phase_commands(s);
    take_samples(s);
    if (s == sched_.end_step) break;
    if (s == next_control_) {
      next_control_ += sched_.control_stride;
      control_tick();
    }
    apply_forces();
    world_->step();
  }
  result_.stats = metrics_->stats(world_->contact_onsets());
  result_.stats.contact_steps = contact_steps_;
  result_.stats.crashed_robots = crashed_count_;
  result_.stats.first_crash_s = first_crash_s_;
  result_.stats.leader_crashed = crashed_[leader_] != 0;
}

void Flight::sample_trace(long step, double tracking_error_m, bool flocking) {
  const double t = sched_.time_s(step);
  for (int i = 0; i < n_; ++i) {
    TraceSample row;
    row.t_s = t;
    row.robot = i;
    row.p_W = p_[i];
    row.v_W = v_[i];
    row.is_leader = i == leader_;
    row.crashed = crashed_[i] != 0;
    row.tracking_error_m = (flocking && i == leader_) ? tracking_error_m : 0.0;
    trace_->samples.push_back(row);
  }
}

}  // namespace

FlightSchedule make_schedule(const FlightSpec& spec) {
  const FlightConfig& f = spec.flight;
  validate(f);
  FlightSchedule s;
  s.physics_hz = f.physics_hz;
  const double total_steps = (f.climb_s + f.random_velocity_s + f.flocking_s) * f.physics_hz;
  if (!(total_steps <= kMaxSteps)) {
    throw ConfigError(
        format("flight: %g physics steps is too many (at most %g)", total_steps, kMaxSteps));
  }
  s.control_stride = stride_of(f.control_hz, f.physics_hz, "flight.control_hz");
  s.sample_stride = stride_of(f.sample_hz, f.physics_hz, "flight.sample_hz");
  if (!(spec.observation_hz <= f.physics_hz)) {
    throw ConfigError(format("observation_hz must be in (0, physics_hz = %g], got %g", f.physics_hz,
                             spec.observation_hz));
  }
  s.observation_stride = stride_of(spec.observation_hz, f.physics_hz, "observation_hz");
  s.climb_steps = steps_of(f.climb_s, f.physics_hz);
  s.flocking_start_step = s.climb_steps + steps_of(f.random_velocity_s, f.physics_hz);
  s.end_step = s.flocking_start_step + steps_of(f.flocking_s, f.physics_hz);
  s.metric_start_step = s.flocking_start_step + steps_of(f.settle_s, f.physics_hz);
  s.metric_samples = samples_between(s.metric_start_step, s.end_step, s.sample_stride);
  s.observation_samples = samples_between(s.metric_start_step, s.end_step, s.observation_stride);
  s.trace_samples = samples_between(0, s.end_step, s.sample_stride);
  if (s.metric_samples < 1) throw ConfigError("flight: no metric samples after flight.settle_s");
  const double floats = static_cast<double>(s.observation_samples) * f.robots * 3.0;
  if (floats > kMaxObservationFloats) {
    throw ConfigError(format("observation_hz: %g observation values is too many (at most %g)",
                             floats, kMaxObservationFloats));
  }
  return s;
}

FlightResult simulate_flight(const FlightSpec& spec, FlightTrace* trace, const SimulatorOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  FlightResult result;
  result.robots = spec.flight.robots;
  try {
    const FlightSchedule sched = make_schedule(spec);
    check_genes(spec.genes);
    Flight flight(spec, sched, result, trace, options);
    flight.run();
  } catch (const ConfigError& e) {
    result.status = FlightStatus::error;
    result.error = std::string("invalid flight spec: ") + e.what();
  } catch (const std::exception& e) {
    result.status = FlightStatus::error;
    result.error = std::string("flight failed: ") + e.what();
  } catch (...) {
    result.status = FlightStatus::error;
    result.error = "flight failed: unknown exception";
  }
  if (result.status == FlightStatus::error) {
    result.observations.clear();
    result.observation_samples = 0;
    result.stats = FlightStats{};
  }
  result.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace privflock
