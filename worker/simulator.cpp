#include "worker/simulator.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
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

class Flight {
 public:
  Flight(const FlightSpec& spec, const FlightSchedule& sched, FlightResult& result,
         FlightTrace* trace)
      : spec_(spec), f_(spec.flight), sched_(sched), result_(result), trace_(trace) {}

  void run();

 private:
  bool diverged(long step);
  void sample(long step, double tracking_error_m, bool flocking);

  const FlightSpec& spec_;
  const FlightConfig& f_;
  const FlightSchedule& sched_;
  FlightResult& result_;
  FlightTrace* trace_;
  int n_ = 0;
  int leader_ = -1;
  std::vector<Vec3> p_, v_, p_obs_, cmd_;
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

void Flight::run() {
  n_ = f_.robots;
  const Genes& g = spec_.genes;
  const RobotModel& robot = f_.robot;

  std::vector<Vec3> start = lattice_formation(n_, f_.lattice_spacing_m * g.spread);
  leader_ = choose_leader(start, g.leader_x, g.leader_y);
  result_.leader_id = leader_;
  result_.robots = n_;
  if (trace_ != nullptr) {
    trace_->robots = n_;
    trace_->leader_id = leader_;
    trace_->samples.clear();
    trace_->samples.reserve(static_cast<std::size_t>(sched_.trace_samples) *
                            static_cast<std::size_t>(n_));
  }
  for (Vec3& s : start) s.z = robot.radius_m;  // resting on the ground

  // Random initial conditions, drawn in a fixed order from the init stream.
  Rng init_rng(derive_seed(spec_.seed, {kInitStream}));
  Rng obs_rng(derive_seed(spec_.seed, {kObservationStream}));
  Rng act_rng(derive_seed(spec_.seed, {kActuationStream}));
  std::vector<Vec3> climb_cmd(static_cast<std::size_t>(n_));
  std::vector<Vec3> random_cmd(static_cast<std::size_t>(n_));
  for (int i = 0; i < n_; ++i) {
    const double altitude = init_rng.uniform(f_.min_altitude_m, f_.max_altitude_m);
    const double vz = f_.climb_s > 0.0 ? (altitude - start[i].z) / f_.climb_s : 0.0;
    climb_cmd[i] = clamp_speed({0.0, 0.0, vz}, robot.max_speed_mps);
  }
  const double vr = f_.random_velocity_mps;
  for (int i = 0; i < n_; ++i) {
    const double x = init_rng.uniform(-vr, vr);
    const double y = init_rng.uniform(-vr, vr);
    const double z = init_rng.uniform(-vr, vr);
    random_cmd[i] = clamp_speed({x, y, z}, robot.max_speed_mps);
  }

  PhysicsWorld world(robot, start, f_.physics_hz);
  LeaderTracker tracker(f_.trajectory, f_.trajectory_shape);
  FlockController controller(follower_params(g), leader_params(g), g.omega);
  MetricsAccumulator metrics(n_, f_.sensing_range_m, sched_.metric_samples);
  result_.observation_samples = sched_.observation_samples;
  result_.observations.clear();
  result_.observations.reserve(static_cast<std::size_t>(sched_.observation_samples) *
                               static_cast<std::size_t>(n_) * 3);
  p_.assign(static_cast<std::size_t>(n_), Vec3{});
  v_.assign(static_cast<std::size_t>(n_), Vec3{});
  p_obs_.assign(static_cast<std::size_t>(n_), Vec3{});
  cmd_.assign(static_cast<std::size_t>(n_), Vec3{});

  const double obs_std = f_.noise.observation_std_m;
  const double act_std = f_.noise.actuation_std_mps;
  long next_metric = sched_.metric_start_step;
  long next_observation = sched_.metric_start_step;
  long next_trace = 0;
  long next_control = sched_.flocking_start_step;
  for (long s = 0;; ++s) {
    world.read_state(p_, v_);
    if (diverged(s)) return;

    // Phase commands.
    if (s == 0 && sched_.climb_steps > 0) cmd_.assign(climb_cmd.begin(), climb_cmd.end());
    if (s == sched_.climb_steps && s < sched_.flocking_start_step) {
      cmd_.assign(random_cmd.begin(), random_cmd.end());
    }
    const bool flocking = s >= sched_.flocking_start_step;
    if (s == sched_.flocking_start_step) tracker.anchor(p_[leader_]);

    // Samples (before this step's controller tick).
    // Integer step counters decide every event (no floating time, no modulo).
    const bool metric_sample = s == next_metric;
    const bool observation_sample = s == next_observation;
    const bool trace_sample = trace_ != nullptr && s == next_trace;
    if (metric_sample) next_metric += sched_.sample_stride;
    if (observation_sample) next_observation += sched_.observation_stride;
    if (trace_sample) next_trace += sched_.sample_stride;
    const double tracking_error =
        (flocking && (metric_sample || trace_sample)) ? tracker.tracking_error(p_[leader_]) : 0.0;
    if (metric_sample) metrics.add_sample(p_, v_, tracking_error);
    if (observation_sample) {
      for (const Vec3& p : p_) {
        result_.observations.push_back(static_cast<float>(p.x));
        result_.observations.push_back(static_cast<float>(p.y));
        result_.observations.push_back(static_cast<float>(p.z));
      }
    }
    if (trace_sample) sample(s, tracking_error, flocking);
    if (s == sched_.end_step) break;

    // Controller tick.
    if (s == next_control) {
      next_control += sched_.control_stride;
      for (int i = 0; i < n_; ++i)
        p_obs_[i] = obs_std > 0.0 ? p_[i] + noise3(obs_rng, obs_std) : p_[i];
      const LeaderTracker::Tick tick = tracker.tick(p_obs_[leader_]);
      controller.commands(p_obs_, v_, leader_, tick.target_W, cmd_);
      for (Vec3& c : cmd_) {
        if (act_std > 0.0) c += noise3(act_rng, act_std);
        c = clamp_speed(c, robot.max_speed_mps);
      }
    }

    // Physics.
    for (int i = 0; i < n_; ++i)
      world.apply_force(i, velocity_tracking_force(robot, cmd_[i], v_[i]));
    world.step();
  }

  result_.stats = metrics.stats(world.contact_onsets());
}

void Flight::sample(long step, double tracking_error_m, bool flocking) {
  const double t = sched_.time_s(step);
  for (int i = 0; i < n_; ++i) {
    TraceSample row;
    row.t_s = t;
    row.robot = i;
    row.p_W = p_[i];
    row.v_W = v_[i];
    row.is_leader = i == leader_;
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

FlightResult simulate_flight(const FlightSpec& spec, FlightTrace* trace) {
  const auto t0 = std::chrono::steady_clock::now();
  FlightResult result;
  result.robots = spec.flight.robots;
  try {
    const FlightSchedule sched = make_schedule(spec);
    check_genes(spec.genes);
    Flight flight(spec, sched, result, trace);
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
