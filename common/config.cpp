#include "common/config.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

namespace privflock {

using nlohmann::json;

const char* to_string(TrajectoryKind kind) {
  switch (kind) {
    case TrajectoryKind::line: return "line";
    case TrajectoryKind::sine: return "sine";
    case TrajectoryKind::chevron: return "chevron";
  }
  return "?";
}

TrajectoryKind trajectory_from_string(const std::string& name, const std::string& path) {
  if (name == "line") return TrajectoryKind::line;
  if (name == "sine") return TrajectoryKind::sine;
  if (name == "chevron") return TrajectoryKind::chevron;
  throw ConfigError(path + " must be one of \"line\", \"sine\", \"chevron\", got \"" + name + "\"");
}

int DiscriminatorConfig::samples_per_window() const {
  return static_cast<int>(std::lround(window_s * rate_hz)) + 1;
}

namespace {

// ---------------------------------------------------------------------------
// Enum names shared by the reader and the writer.
template <class E>
struct EnumName {
  E value;
  const char* name;
};
constexpr EnumName<Selection> kSelections[]{{Selection::truncated, "truncated"},
                                            {Selection::tournament, "tournament"}};
constexpr EnumName<Crossover> kCrossovers[]{{Crossover::single_point, "single"},
                                            {Crossover::sbx, "sbx"}};
constexpr EnumName<Mutation> kMutations[]{{Mutation::uniform, "uniform"},
                                          {Mutation::polynomial, "polynomial"}};

template <class E, std::size_t K>
const char* enum_name(const EnumName<E> (&table)[K], E v) {
  for (const auto& e : table)
    if (e.value == v) return e.name;
  return "?";
}

std::string json_type(const json& v) { return v.type_name(); }

std::string quote(const std::string& s) { return "\"" + s + "\""; }

// Reads one JSON object: typed getters that name the JSON path on error, and
// finish() which rejects keys nobody asked for.
class Section {
 public:
  Section(const json& j, std::string path) : j_(j), path_(std::move(path)) {
    if (!j_.is_object())
      throw ConfigError(where() + " must be an object, got " + json_type(j_));
  }

  std::string at(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

  const json* find(const std::string& key) {
    seen_.insert(key);
    auto it = j_.find(key);
    return it == j_.end() ? nullptr : &*it;
  }

  void number(const std::string& key, double& out) {
    if (const json* v = find(key)) {
      if (!v->is_number()) throw ConfigError(at(key) + " must be a number, got " + json_type(*v));
      out = v->get<double>();
      if (!std::isfinite(out)) throw ConfigError(at(key) + " must be finite");
    }
  }

  void integer(const std::string& key, int& out) {
    if (const json* v = find(key)) {
      if (!is_integral(*v)) throw ConfigError(at(key) + " must be an integer, got " + v->dump());
      const double d = v->get<double>();
      if (d < std::numeric_limits<int>::min() || d > std::numeric_limits<int>::max())
        throw ConfigError(at(key) + " is out of range, got " + v->dump());
      out = static_cast<int>(v->get<long long>());
    }
  }

  void unsigned64(const std::string& key, std::uint64_t& out) {
    if (const json* v = find(key)) {
      if (v->is_number_unsigned()) {
        out = v->get<std::uint64_t>();
      } else if (v->is_number_integer() && v->get<long long>() >= 0) {
        out = static_cast<std::uint64_t>(v->get<long long>());
      } else {
        throw ConfigError(at(key) + " must be a non-negative integer, got " + v->dump());
      }
    }
  }

  void boolean(const std::string& key, bool& out) {
    if (const json* v = find(key)) {
      if (!v->is_boolean()) throw ConfigError(at(key) + " must be true or false, got " + v->dump());
      out = v->get<bool>();
    }
  }

  void string(const std::string& key, std::string& out) {
    if (const json* v = find(key)) {
      if (!v->is_string()) throw ConfigError(at(key) + " must be a string, got " + json_type(*v));
      out = v->get<std::string>();
    }
  }

  void trajectory(const std::string& key, TrajectoryKind& out) {
    std::string name;
    if (find_string(key, name)) out = trajectory_from_string(name, at(key));
  }

  template <class E, std::size_t K>
  void enumeration(const std::string& key, E& out, const EnumName<E> (&table)[K]) {
    std::string name;
    if (!find_string(key, name)) return;
    for (const auto& e : table) {
      if (name == e.name) {
        out = e.value;
        return;
      }
    }
    std::string allowed;
    for (const auto& e : table) allowed += (allowed.empty() ? "" : ", ") + quote(e.name);
    throw ConfigError(at(key) + " must be one of " + allowed + ", got " + quote(name));
  }

  void numbers(const std::string& key, std::vector<double>& out) {
    if (const json* v = find(key)) {
      if (!v->is_array()) throw ConfigError(at(key) + " must be an array of numbers, got " + json_type(*v));
      std::vector<double> r;
      for (std::size_t i = 0; i < v->size(); ++i) {
        const json& x = (*v)[i];
        const std::string p = at(key) + "[" + std::to_string(i) + "]";
        if (!x.is_number()) throw ConfigError(p + " must be a number, got " + json_type(x));
        r.push_back(x.get<double>());
        if (!std::isfinite(r.back())) throw ConfigError(p + " must be finite");
      }
      out = std::move(r);
    }
  }

  void trajectories(const std::string& key, std::vector<TrajectoryKind>& out) {
    if (const json* v = find(key)) {
      if (!v->is_array()) throw ConfigError(at(key) + " must be an array of trajectory names, got " + json_type(*v));
      std::vector<TrajectoryKind> r;
      for (std::size_t i = 0; i < v->size(); ++i) {
        const std::string p = at(key) + "[" + std::to_string(i) + "]";
        const json& x = (*v)[i];
        if (!x.is_string()) throw ConfigError(p + " must be a string, got " + json_type(x));
        r.push_back(trajectory_from_string(x.get<std::string>(), p));
      }
      out = std::move(r);
    }
  }

  // A nested object, or nullptr when absent.
  const json* object(const std::string& key) {
    const json* v = find(key);
    if (v && !v->is_object()) throw ConfigError(at(key) + " must be an object, got " + json_type(*v));
    return v;
  }

  void finish() const {
    for (auto it = j_.begin(); it != j_.end(); ++it) {
      if (!seen_.count(it.key())) {
        std::string known;
        for (const auto& k : seen_) known += (known.empty() ? "" : ", ") + k;
        throw ConfigError("unknown key " + quote(at(it.key())) + " (known keys here: " + known + ")");
      }
    }
  }

 private:
  std::string where() const { return path_.empty() ? "the experiment" : path_; }

  static bool is_integral(const json& v) {
    if (v.is_number_integer()) return true;
    if (v.is_number_float()) {
      const double d = v.get<double>();
      return std::isfinite(d) && d == std::floor(d);
    }
    return false;
  }

  bool find_string(const std::string& key, std::string& out) {
    const json* v = find(key);
    if (!v) return false;
    if (!v->is_string()) throw ConfigError(at(key) + " must be a string, got " + json_type(*v));
    out = v->get<std::string>();
    return true;
  }

  const json& j_;
  std::string path_;
  std::set<std::string> seen_;
};

// ---------------------------------------------------------------------------
// Range checks: one place, used for parsed files and for structs built in code
// (e.g. a flight spec that arrived over DDS).

std::string fmt(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

struct Range {
  double lo, hi;
  bool lo_open = false, hi_open = false;
};

void check(const std::string& path, double v, Range r) {
  const bool ok = std::isfinite(v) && (r.lo_open ? v > r.lo : v >= r.lo) && (r.hi_open ? v < r.hi : v <= r.hi);
  if (!ok) {
    throw ConfigError(path + " must be in " + (r.lo_open ? "(" : "[") + fmt(r.lo) + ", " + fmt(r.hi) +
                      (r.hi_open ? ")" : "]") + ", got " + fmt(v));
  }
}

Range closed(double lo, double hi) { return {lo, hi, false, false}; }
Range open_lo(double lo, double hi) { return {lo, hi, true, false}; }
Range open_hi(double lo, double hi) { return {lo, hi, false, true}; }

// True when `hz` divides `base_hz` into a whole number of steps.
bool divides(double base_hz, double hz) {
  const double ratio = base_hz / hz;
  return std::fabs(ratio - std::round(ratio)) < 1e-9 * ratio;
}

void check_divides(const std::string& path, double hz, const std::string& base_path, double base_hz) {
  if (!divides(base_hz, hz)) {
    throw ConfigError(path + " (" + fmt(hz) + " Hz) must divide " + base_path + " (" + fmt(base_hz) +
                      " Hz) into a whole number of steps");
  }
}

void validate_objective(const ObjectiveConfig& o) {
  if (o.weights.size() != 9)
    throw ConfigError("objective.weights must have 9 entries (one per metric), got " +
                      std::to_string(o.weights.size()));
  check("objective.spacing_min_m", o.spacing_min_m, closed(0, 1000));
  check("objective.spacing_max_m", o.spacing_max_m, closed(o.spacing_min_m, 1000));
  check("objective.speed_target_mps", o.speed_target_mps, open_lo(0, 100));
  check("objective.speed_floor_mps", o.speed_floor_mps, open_hi(0, o.speed_target_mps));
  check("objective.speed_floor_penalty", o.speed_floor_penalty, closed(0, 1e6));
  check("objective.alignment_epsilon", o.alignment_epsilon, open_lo(0, 1));
  check("objective.kappa", o.kappa, closed(-1e9, 1e9));
  check("objective.beta", o.beta, closed(0, 1));
  check("objective.gamma", o.gamma, open_lo(0, 1e6));
}

void validate_ga(const GaConfig& g) {
  check("ga.population", g.population, closed(2, 10000));
  check("ga.generations", g.generations, closed(0, 100000));
  check("ga.selection_param", g.selection_param, closed(1, g.population));
  check("ga.crossover_probability", g.crossover_probability, closed(0, 1));
  check("ga.eta_c", g.eta_c, closed(1, 100));
  check("ga.mutation_probability", g.mutation_probability, closed(0, 1));
  check("ga.eta_m", g.eta_m, closed(1, 100));
}

void validate_discriminator(const DiscriminatorConfig& d, const FlightConfig& f) {
  check("discriminator.window_s", d.window_s, closed(0.5, 600));
  check("discriminator.rate_hz", d.rate_hz, open_lo(0, 100));
  check_divides("discriminator.rate_hz", d.rate_hz, "flight.physics_hz", f.physics_hz);
  const double samples = d.window_s * d.rate_hz;
  if (std::fabs(samples - std::round(samples)) > 1e-9)
    throw ConfigError("discriminator.window_s x discriminator.rate_hz must be a whole number of samples, got " +
                      fmt(samples));
  if (d.window_s > f.flocking_s - f.settle_s)
    throw ConfigError("discriminator.window_s (" + fmt(d.window_s) +
                      " s) must fit in the observed flight, flight.flocking_s - flight.settle_s = " +
                      fmt(f.flocking_s - f.settle_s) + " s");
  check("discriminator.conv_channels", d.conv_channels, closed(1, 1024));
  check("discriminator.hidden", d.hidden, closed(1, 65536));
  check("discriminator.dropout", d.dropout, open_hi(0, 1));
  check("discriminator.learning_rate", d.learning_rate, open_lo(0, 10));
  check("discriminator.momentum", d.momentum, open_hi(0, 1));
  check("discriminator.weight_decay", d.weight_decay, closed(0, 1));
  check("discriminator.grad_clip", d.grad_clip, open_lo(0, 1e6));
  check("discriminator.batch_size", d.batch_size, closed(1, 100000));
  check("discriminator.train_flights", d.train_flights, closed(1, 1e6));
  check("discriminator.train_f_threshold", d.train_f_threshold, closed(-1e12, 1e12));
  check("discriminator.epochs_per_generation", d.epochs_per_generation, closed(0, 1000));
}

void validate_pretrain(const PretrainConfig& p) {
  check("pretrain.flights", p.flights, closed(0, 1e6));
  check("pretrain.epochs", p.epochs, closed(0, 1e6));
  check("pretrain.test_fraction", p.test_fraction, open_hi(0, 1));
  if (p.trajectories.empty()) throw ConfigError("pretrain.trajectories must name at least one trajectory");
}

void validate_cluster(const ClusterConfig& c) {
  check("cluster.domain", c.domain, closed(1, 232));
  check("cluster.task_timeout_factor", c.task_timeout_factor, closed(1, 1000));
  check("cluster.task_timeout_min_s", c.task_timeout_min_s, closed(1, 1e6));
  check("cluster.max_attempts", c.max_attempts, closed(1, 100));
  check("cluster.lease_s", c.lease_s, closed(0.5, 600));
}

// ---------------------------------------------------------------------------
// Readers, one per section; each fills in only the keys present.

void read_shape(const json& j, const std::string& path, TrajectoryShape& s) {
  Section r(j, path);
  r.number("sine_amplitude_m", s.sine_amplitude_m);
  r.number("sine_period_ratio_m", s.sine_period_ratio_m);
  r.number("chevron_period_m", s.chevron_period_m);
  r.number("chevron_half_width_m", s.chevron_half_width_m);
  r.number("lookahead_m", s.lookahead_m);
  r.finish();
}

void read_robot(const json& j, const std::string& path, RobotModel& m) {
  Section r(j, path);
  r.number("mass_kg", m.mass_kg);
  r.number("radius_m", m.radius_m);
  r.number("max_speed_mps", m.max_speed_mps);
  r.number("max_accel_mps2", m.max_accel_mps2);
  r.number("max_vertical_accel_mps2", m.max_vertical_accel_mps2);
  r.number("velocity_gain_per_s", m.velocity_gain_per_s);
  r.number("drag_per_s", m.drag_per_s);
  r.boolean("drag_feedforward", m.drag_feedforward);
  r.finish();
}

void read_noise(const json& j, const std::string& path, NoiseConfig& n) {
  Section r(j, path);
  r.number("observation_std_m", n.observation_std_m);
  r.number("actuation_std_mps", n.actuation_std_mps);
  r.finish();
}

void read_flight(const json& j, const std::string& path, FlightConfig& f) {
  Section r(j, path);
  r.integer("robots", f.robots);
  r.trajectory("trajectory", f.trajectory);
  if (const json* v = r.object("trajectory_shape")) read_shape(*v, r.at("trajectory_shape"), f.trajectory_shape);
  r.number("climb_s", f.climb_s);
  r.number("min_altitude_m", f.min_altitude_m);
  r.number("max_altitude_m", f.max_altitude_m);
  r.number("random_velocity_s", f.random_velocity_s);
  r.number("random_velocity_mps", f.random_velocity_mps);
  r.number("flocking_s", f.flocking_s);
  r.number("settle_s", f.settle_s);
  r.number("physics_hz", f.physics_hz);
  r.number("control_hz", f.control_hz);
  r.number("sample_hz", f.sample_hz);
  r.number("lattice_spacing_m", f.lattice_spacing_m);
  r.number("sensing_range_m", f.sensing_range_m);
  if (const json* v = r.object("robot")) read_robot(*v, r.at("robot"), f.robot);
  if (const json* v = r.object("noise")) read_noise(*v, r.at("noise"), f.noise);
  r.finish();
}

void read_objective(const json& j, ObjectiveConfig& o) {
  Section r(j, "objective");
  r.numbers("weights", o.weights);
  r.number("spacing_min_m", o.spacing_min_m);
  r.number("spacing_max_m", o.spacing_max_m);
  r.number("speed_target_mps", o.speed_target_mps);
  r.number("speed_floor_mps", o.speed_floor_mps);
  r.number("speed_floor_penalty", o.speed_floor_penalty);
  r.number("alignment_epsilon", o.alignment_epsilon);
  r.number("kappa", o.kappa);
  r.number("beta", o.beta);
  r.number("gamma", o.gamma);
  r.finish();
}

void read_ga(const json& j, GaConfig& g) {
  Section r(j, "ga");
  r.integer("population", g.population);
  r.integer("generations", g.generations);
  r.enumeration("selection", g.selection, kSelections);
  r.integer("selection_param", g.selection_param);
  r.enumeration("crossover", g.crossover, kCrossovers);
  r.number("crossover_probability", g.crossover_probability);
  r.number("eta_c", g.eta_c);
  r.enumeration("mutation", g.mutation, kMutations);
  r.number("mutation_probability", g.mutation_probability);
  r.number("eta_m", g.eta_m);
  r.boolean("rescore_parents", g.rescore_parents);
  r.finish();
}

void read_discriminator(const json& j, DiscriminatorConfig& d) {
  Section r(j, "discriminator");
  r.number("window_s", d.window_s);
  r.number("rate_hz", d.rate_hz);
  r.integer("conv_channels", d.conv_channels);
  r.integer("hidden", d.hidden);
  r.number("dropout", d.dropout);
  r.number("learning_rate", d.learning_rate);
  r.number("momentum", d.momentum);
  r.number("weight_decay", d.weight_decay);
  r.number("grad_clip", d.grad_clip);
  r.integer("batch_size", d.batch_size);
  r.integer("train_flights", d.train_flights);
  r.number("train_f_threshold", d.train_f_threshold);
  r.integer("epochs_per_generation", d.epochs_per_generation);
  r.finish();
}

void read_pretrain(const json& j, PretrainConfig& p) {
  Section r(j, "pretrain");
  r.integer("flights", p.flights);
  r.integer("epochs", p.epochs);
  r.number("test_fraction", p.test_fraction);
  r.trajectories("trajectories", p.trajectories);
  r.string("weights", p.weights);
  r.finish();
}

void read_cluster(const json& j, ClusterConfig& c) {
  Section r(j, "cluster");
  r.integer("domain", c.domain);
  r.string("profile", c.profile);
  r.number("task_timeout_factor", c.task_timeout_factor);
  r.number("task_timeout_min_s", c.task_timeout_min_s);
  r.integer("max_attempts", c.max_attempts);
  r.number("lease_s", c.lease_s);
  r.finish();
}

}  // namespace

// ---------------------------------------------------------------------------

void validate(const FlightConfig& f, const std::string& p) {
  check(p + ".robots", f.robots, closed(2, 1000));
  const TrajectoryShape& s = f.trajectory_shape;
  check(p + ".trajectory_shape.sine_amplitude_m", s.sine_amplitude_m, open_lo(0, 100));
  check(p + ".trajectory_shape.sine_period_ratio_m", s.sine_period_ratio_m, open_lo(0, 1000));
  check(p + ".trajectory_shape.chevron_period_m", s.chevron_period_m, open_lo(0, 10000));
  check(p + ".trajectory_shape.chevron_half_width_m", s.chevron_half_width_m, open_lo(0, 1000));
  check(p + ".trajectory_shape.lookahead_m", s.lookahead_m, open_lo(0, 100));
  check(p + ".climb_s", f.climb_s, closed(0, 60));
  check(p + ".min_altitude_m", f.min_altitude_m, closed(0.5, 1000));
  check(p + ".max_altitude_m", f.max_altitude_m, closed(f.min_altitude_m, 1000));
  check(p + ".random_velocity_s", f.random_velocity_s, closed(0, 60));
  check(p + ".random_velocity_mps", f.random_velocity_mps, closed(0, 10));
  check(p + ".flocking_s", f.flocking_s, closed(1, 3600));
  check(p + ".settle_s", f.settle_s, open_hi(0, f.flocking_s));
  check(p + ".physics_hz", f.physics_hz, closed(10, 10000));
  check(p + ".control_hz", f.control_hz, closed(1, f.physics_hz));
  check_divides(p + ".control_hz", f.control_hz, p + ".physics_hz", f.physics_hz);
  check(p + ".sample_hz", f.sample_hz, closed(0.1, f.physics_hz));
  check_divides(p + ".sample_hz", f.sample_hz, p + ".physics_hz", f.physics_hz);
  check(p + ".lattice_spacing_m", f.lattice_spacing_m, open_lo(0, 100));
  check(p + ".sensing_range_m", f.sensing_range_m, open_lo(0, 1000));
  const RobotModel& m = f.robot;
  check(p + ".robot.mass_kg", m.mass_kg, open_lo(0, 100));
  check(p + ".robot.radius_m", m.radius_m, open_lo(0, 5));
  check(p + ".robot.max_speed_mps", m.max_speed_mps, open_lo(0, 100));
  check(p + ".robot.max_accel_mps2", m.max_accel_mps2, open_lo(0, 100));
  check(p + ".robot.max_vertical_accel_mps2", m.max_vertical_accel_mps2, open_lo(0, 100));
  check(p + ".robot.velocity_gain_per_s", m.velocity_gain_per_s, open_lo(0, 1000));
  check(p + ".robot.drag_per_s", m.drag_per_s, closed(0, 100));
  check(p + ".noise.observation_std_m", f.noise.observation_std_m, closed(0, 10));
  check(p + ".noise.actuation_std_mps", f.noise.actuation_std_mps, closed(0, 10));
}

void validate(const Experiment& e) {
  if (e.name.empty()) throw ConfigError("name must be a non-empty string");
  validate(e.flight);
  validate_objective(e.objective);
  validate_ga(e.ga);
  validate_discriminator(e.discriminator, e.flight);
  validate_pretrain(e.pretrain);
  validate_cluster(e.cluster);
}

FlightConfig parse_flight(const json& j, const std::string& path) {
  FlightConfig f;
  read_flight(j, path, f);
  validate(f, path);
  return f;
}

Experiment parse_experiment(const json& j) {
  Experiment e;
  Section r(j, "");
  r.string("name", e.name);
  r.unsigned64("seed", e.seed);
  if (const json* v = r.object("flight")) read_flight(*v, "flight", e.flight);
  if (const json* v = r.object("objective")) read_objective(*v, e.objective);
  if (const json* v = r.object("ga")) read_ga(*v, e.ga);
  if (const json* v = r.object("discriminator")) read_discriminator(*v, e.discriminator);
  if (const json* v = r.object("pretrain")) read_pretrain(*v, e.pretrain);
  if (const json* v = r.object("cluster")) read_cluster(*v, e.cluster);
  r.finish();
  validate(e);
  return e;
}

Experiment load_experiment(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot open experiment file");
  json j;
  try {
    j = json::parse(in);
  } catch (const json::parse_error& err) {
    throw ConfigError(path + ": not valid JSON: " + err.what());
  }
  Experiment e;
  try {
    e = parse_experiment(j);
  } catch (const ConfigError& err) {
    throw ConfigError(path + ": " + err.what());
  }
  // Files named in an experiment are relative to the experiment file's folder.
  const std::filesystem::path base = std::filesystem::path(path).parent_path();
  for (std::string* file : {&e.pretrain.weights, &e.cluster.profile}) {
    if (!file->empty() && std::filesystem::path(*file).is_relative()) *file = (base / *file).lexically_normal().string();
  }
  return e;
}

// ---------------------------------------------------------------------------

json to_json(const FlightConfig& f) {
  const TrajectoryShape& s = f.trajectory_shape;
  const RobotModel& m = f.robot;
  return json{
      {"robots", f.robots},
      {"trajectory", to_string(f.trajectory)},
      {"trajectory_shape",
       {{"sine_amplitude_m", s.sine_amplitude_m},
        {"sine_period_ratio_m", s.sine_period_ratio_m},
        {"chevron_period_m", s.chevron_period_m},
        {"chevron_half_width_m", s.chevron_half_width_m},
        {"lookahead_m", s.lookahead_m}}},
      {"climb_s", f.climb_s},
      {"min_altitude_m", f.min_altitude_m},
      {"max_altitude_m", f.max_altitude_m},
      {"random_velocity_s", f.random_velocity_s},
      {"random_velocity_mps", f.random_velocity_mps},
      {"flocking_s", f.flocking_s},
      {"settle_s", f.settle_s},
      {"physics_hz", f.physics_hz},
      {"control_hz", f.control_hz},
      {"sample_hz", f.sample_hz},
      {"lattice_spacing_m", f.lattice_spacing_m},
      {"sensing_range_m", f.sensing_range_m},
      {"robot",
       {{"mass_kg", m.mass_kg},
        {"radius_m", m.radius_m},
        {"max_speed_mps", m.max_speed_mps},
        {"max_accel_mps2", m.max_accel_mps2},
        {"max_vertical_accel_mps2", m.max_vertical_accel_mps2},
        {"velocity_gain_per_s", m.velocity_gain_per_s},
        {"drag_per_s", m.drag_per_s},
        {"drag_feedforward", m.drag_feedforward}}},
      {"noise",
       {{"observation_std_m", f.noise.observation_std_m},
        {"actuation_std_mps", f.noise.actuation_std_mps}}},
  };
}

json to_json(const Experiment& e) {
  const ObjectiveConfig& o = e.objective;
  const GaConfig& g = e.ga;
  const DiscriminatorConfig& d = e.discriminator;
  const PretrainConfig& p = e.pretrain;
  const ClusterConfig& c = e.cluster;
  json trajectories = json::array();
  for (TrajectoryKind k : p.trajectories) trajectories.push_back(to_string(k));
  return json{
      {"name", e.name},
      {"seed", e.seed},
      {"flight", to_json(e.flight)},
      {"objective",
       {{"weights", o.weights},
        {"spacing_min_m", o.spacing_min_m},
        {"spacing_max_m", o.spacing_max_m},
        {"speed_target_mps", o.speed_target_mps},
        {"speed_floor_mps", o.speed_floor_mps},
        {"speed_floor_penalty", o.speed_floor_penalty},
        {"alignment_epsilon", o.alignment_epsilon},
        {"kappa", o.kappa},
        {"beta", o.beta},
        {"gamma", o.gamma}}},
      {"ga",
       {{"population", g.population},
        {"generations", g.generations},
        {"selection", enum_name(kSelections, g.selection)},
        {"selection_param", g.selection_param},
        {"crossover", enum_name(kCrossovers, g.crossover)},
        {"crossover_probability", g.crossover_probability},
        {"eta_c", g.eta_c},
        {"mutation", enum_name(kMutations, g.mutation)},
        {"mutation_probability", g.mutation_probability},
        {"eta_m", g.eta_m},
        {"rescore_parents", g.rescore_parents}}},
      {"discriminator",
       {{"window_s", d.window_s},
        {"rate_hz", d.rate_hz},
        {"conv_channels", d.conv_channels},
        {"hidden", d.hidden},
        {"dropout", d.dropout},
        {"learning_rate", d.learning_rate},
        {"momentum", d.momentum},
        {"weight_decay", d.weight_decay},
        {"grad_clip", d.grad_clip},
        {"batch_size", d.batch_size},
        {"train_flights", d.train_flights},
        {"train_f_threshold", d.train_f_threshold},
        {"epochs_per_generation", d.epochs_per_generation}}},
      {"pretrain",
       {{"flights", p.flights},
        {"epochs", p.epochs},
        {"test_fraction", p.test_fraction},
        {"trajectories", trajectories},
        {"weights", p.weights}}},
      {"cluster",
       {{"domain", c.domain},
        {"profile", c.profile},
        {"task_timeout_factor", c.task_timeout_factor},
        {"task_timeout_min_s", c.task_timeout_min_s},
        {"max_attempts", c.max_attempts},
        {"lease_s", c.lease_s}}},
  };
}

}  // namespace privflock
