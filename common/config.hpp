// Experiment configuration: typed structs for every section of an experiment
// file, with the paper's defaults in-class, and the JSON reader/writer.
//
// Each struct lists its keys once, in a static visit(): JSON key, field,
// allowed values, unit and a one-line meaning. The reader, the range checks,
// the writer and the docs test (docs/experiment-file.md) all walk that list, so
// a key is added, renamed or re-ranged in one place. Rules that tie several
// keys together (a rate dividing physics_hz, the window fitting the flight,
// SBX's even population) are in validate(), config.cpp.
//
// Units are SI and appear in field names (`_s`, `_hz`, `_m`, `_mps`, `_mps2`).
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json_fwd.hpp>

namespace privflock {

// Thrown for any invalid experiment file or value. what() names the JSON path
// (e.g. "flight.robots") and the allowed range or the bad value.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// ---------------------------------------------------------------------------
// Schema vocabulary: what a visit() says about a key's allowed values.

// One end of a Range: a number, or a sibling key of the same section, e.g.
// Range::closed("min_altitude_m", 1000).
struct Bound {
  double value = 0;
  const char* sibling = nullptr;
  constexpr Bound(double v) : value(v) {}
  template <std::size_t N>
  constexpr Bound(const char (&key)[N]) : sibling(key) {}
};

// A finite number in [lo, hi], (lo, hi] or [lo, hi).
struct Range {
  Bound lo, hi;
  bool lo_open = false, hi_open = false;
  static constexpr Range closed(Bound lo, Bound hi) { return {lo, hi, false, false}; }
  static constexpr Range open_lo(Bound lo, Bound hi) { return {lo, hi, true, false}; }
  static constexpr Range open_hi(Bound lo, Bound hi) { return {lo, hi, false, true}; }
};

// An array with min..max entries; an array of numbers also holds each entry
// to [-limit, limit] (each_within), else only to finite values.
struct Count {
  std::size_t min, max;
  double limit = std::numeric_limits<double>::infinity();
  static constexpr Count exactly(std::size_t n) { return {n, n}; }
  static constexpr Count at_least(std::size_t n) { return {n, std::numeric_limits<std::size_t>::max()}; }
  constexpr Count each_within(double bound) const { return {min, max, bound}; }
};

// A pair [a, b] of finite numbers with lo <= a <= b <= hi (a range to draw from).
struct Interval {
  double lo, hi;
};
struct NonEmpty {};  // a string that is not ""
struct Path {};      // a file name; load_experiment resolves it against the experiment's folder
struct AnyValue {};  // every value of the type (booleans, enums by name, the seed)

// A visitor is called as
//   v(key, field, spec, unit, doc)   for a value (spec: one of the types above),
//   v(key, section, doc)             for a nested section (a struct with visit()).

// ---------------------------------------------------------------------------
// Enumerations and their JSON names (one table each, in documentation order).

template <class E>
struct EnumName {
  E value;
  const char* name;
};

enum class TrajectoryKind { line, sine, chevron };
enum class ContactModel { crash, elastic };
enum class PretrainLeader { uniform, position };
enum class LearningRateSchedule { constant, cosine };
enum class Selection { truncated, tournament };
enum class Crossover { single_point, sbx };
enum class Mutation { uniform, polynomial };
enum class DiscriminatorArchitecture { cnn, set };
enum class ObservationOrder { index, shuffled };

inline constexpr EnumName<TrajectoryKind> kTrajectoryNames[]{
    {TrajectoryKind::line, "line"}, {TrajectoryKind::sine, "sine"}, {TrajectoryKind::chevron, "chevron"}};
inline constexpr EnumName<ContactModel> kContactNames[]{{ContactModel::crash, "crash"},
                                                        {ContactModel::elastic, "elastic"}};
inline constexpr EnumName<PretrainLeader> kPretrainLeaderNames[]{{PretrainLeader::uniform, "uniform"},
                                                                 {PretrainLeader::position, "position"}};
inline constexpr EnumName<LearningRateSchedule> kScheduleNames[]{{LearningRateSchedule::constant, "constant"},
                                                                 {LearningRateSchedule::cosine, "cosine"}};
inline constexpr EnumName<Selection> kSelectionNames[]{{Selection::truncated, "truncated"},
                                                       {Selection::tournament, "tournament"}};
inline constexpr EnumName<Crossover> kCrossoverNames[]{{Crossover::single_point, "single"}, {Crossover::sbx, "sbx"}};
inline constexpr EnumName<Mutation> kMutationNames[]{{Mutation::uniform, "uniform"},
                                                     {Mutation::polynomial, "polynomial"}};
inline constexpr EnumName<DiscriminatorArchitecture> kArchitectureNames[]{{DiscriminatorArchitecture::cnn, "cnn"},
                                                                          {DiscriminatorArchitecture::set, "set"}};
inline constexpr EnumName<ObservationOrder> kObservationOrderNames[]{{ObservationOrder::index, "index"},
                                                                     {ObservationOrder::shuffled, "shuffled"}};

constexpr std::span<const EnumName<TrajectoryKind>> enum_names(TrajectoryKind) { return kTrajectoryNames; }
constexpr std::span<const EnumName<ContactModel>> enum_names(ContactModel) { return kContactNames; }
constexpr std::span<const EnumName<PretrainLeader>> enum_names(PretrainLeader) { return kPretrainLeaderNames; }
constexpr std::span<const EnumName<LearningRateSchedule>> enum_names(LearningRateSchedule) { return kScheduleNames; }
constexpr std::span<const EnumName<Selection>> enum_names(Selection) { return kSelectionNames; }
constexpr std::span<const EnumName<Crossover>> enum_names(Crossover) { return kCrossoverNames; }
constexpr std::span<const EnumName<Mutation>> enum_names(Mutation) { return kMutationNames; }
constexpr std::span<const EnumName<DiscriminatorArchitecture>> enum_names(DiscriminatorArchitecture) {
  return kArchitectureNames;
}
constexpr std::span<const EnumName<ObservationOrder>> enum_names(ObservationOrder) { return kObservationOrderNames; }

template <class E>
concept NamedEnum = requires(E e) { enum_names(e); };

// The JSON name of `v` ("?" for a value outside the table).
template <NamedEnum E>
const char* to_string(E v) {
  for (const auto& n : enum_names(v))
    if (n.value == v) return n.name;
  return "?";
}

// The value named `name`. Throws ConfigError naming `path` and listing the names.
template <NamedEnum E>
E from_string(const std::string& name, const std::string& path) {
  std::string allowed;
  for (const auto& n : enum_names(E{})) {
    if (name == n.name) return n.value;
    allowed += (allowed.empty() ? "\"" : ", \"") + std::string(n.name) + "\"";
  }
  throw ConfigError(path + " must be one of " + allowed + ", got \"" + name + "\"");
}

inline TrajectoryKind trajectory_from_string(const std::string& name, const std::string& path) {
  return from_string<TrajectoryKind>(name, path);
}

// ---------------------------------------------------------------------------
// Sections.

// flight.trajectory_shape: geometry of the leader's reference trajectories.
struct TrajectoryShape {
  double sine_amplitude_m = 5.0;
  double sine_period_ratio_m = 10.0;
  double chevron_period_m = 60.0;
  double chevron_half_width_m = 5.0;
  double lookahead_m = 0.5;

  template <class Self, class V>
  static void visit(Self& s, V& v) {
    v("sine_amplitude_m", s.sine_amplitude_m, Range::open_lo(0, 100), "m", "sine: y = A sin(x / r)");
    v("sine_period_ratio_m", s.sine_period_ratio_m, Range::open_lo(0, 1000), "m", "sine: r");
    v("chevron_period_m", s.chevron_period_m, Range::open_lo(0, 10000), "m", "chevron: zig-zag period along x");
    v("chevron_half_width_m", s.chevron_half_width_m, Range::open_lo(0, 1000), "m", "chevron: one-sided width");
    v("lookahead_m", s.lookahead_m, Range::open_lo(0, 100), "m", "leader's look-ahead distance along x");
  }
};

// flight.robot: the velocity-tracking quadcopter stand-in (AirSim generic quad).
struct RobotModel {
  double mass_kg = 1.0;
  double radius_m = 0.25;
  double max_speed_mps = 6.0;
  double max_accel_mps2 = 6.3;
  double max_vertical_accel_mps2 = 6.3;
  double velocity_gain_per_s = 4.0;
  double drag_per_s = 0.1;
  bool drag_feedforward = true;

  template <class Self, class V>
  static void visit(Self& s, V& v) {
    v("mass_kg", s.mass_kg, Range::open_lo(0, 100), "kg", "body mass");
    v("radius_m", s.radius_m, Range::open_lo(0, 5), "m", "collision sphere radius");
    v("max_speed_mps", s.max_speed_mps, Range::open_lo(0, 100), "m/s", "commanded speed limit");
    v("max_accel_mps2", s.max_accel_mps2, Range::open_lo(0, 100), "m/s²", "horizontal acceleration limit");
    v("max_vertical_accel_mps2", s.max_vertical_accel_mps2, Range::open_lo(0, 100), "m/s²",
      "vertical acceleration limit");
    v("velocity_gain_per_s", s.velocity_gain_per_s, Range::open_lo(0, 1000), "1/s", "tracking gain: a = k (v_cmd - v)");
    v("drag_per_s", s.drag_per_s, Range::closed(0, 100), "1/s", "linear drag, F = -c m v");
    v("drag_feedforward", s.drag_feedforward, AnyValue{}, "",
      "the velocity controller adds c v_cmd, so a robot reaches its commanded velocity");
  }
};

// flight.noise: Gaussian noise, seeded from the flight seed; off by default.
struct NoiseConfig {
  double observation_std_m = 0.0;
  double actuation_std_mps = 0.0;

  template <class Self, class V>
  static void visit(Self& s, V& v) {
    v("observation_std_m", s.observation_std_m, Range::closed(0, 10), "m", "on the positions the controllers see");
    v("actuation_std_mps", s.actuation_std_mps, Range::closed(0, 10), "m/s", "on commanded velocities");
  }
};

// `flight` section: one flight's world, phases and rates.
struct FlightConfig {
  int robots = 9;
  TrajectoryKind trajectory = TrajectoryKind::sine;
  TrajectoryShape trajectory_shape;
  ContactModel contact = ContactModel::crash;
  double climb_s = 3.0;
  double min_altitude_m = 6.0;
  double max_altitude_m = 12.0;
  double random_velocity_s = 3.0;
  double random_velocity_mps = 0.5;
  double flocking_s = 180.0;
  double settle_s = 60.0;
  double physics_hz = 240.0;
  double control_hz = 20.0;  // divides physics_hz
  double sample_hz = 10.0;   // divides physics_hz
  double lattice_spacing_m = 4.0;
  double sensing_range_m = 10.0;
  RobotModel robot;
  NoiseConfig noise;

  template <class Self, class V>
  static void visit(Self& s, V& v) {
    v("robots", s.robots, Range::closed(2, 1000), "", "team size N");
    v("trajectory", s.trajectory, AnyValue{}, "", "the leader's reference trajectory");
    v("trajectory_shape", s.trajectory_shape, "geometry of the leader's reference trajectories");
    v("contact", s.contact, AnyValue{}, "",
      "what touching does: crash (a robot touching another or the ground after take-off falls) or elastic");
    v("climb_s", s.climb_s, Range::closed(0, 60), "s", "phase 1: climb to random altitudes");
    v("min_altitude_m", s.min_altitude_m, Range::closed(0.5, 1000), "m", "lowest climb target");
    v("max_altitude_m", s.max_altitude_m, Range::closed("min_altitude_m", 1000), "m", "highest climb target");
    v("random_velocity_s", s.random_velocity_s, Range::closed(0, 60), "s", "phase 2: random initial velocities");
    v("random_velocity_mps", s.random_velocity_mps, Range::closed(0, 10), "m/s", "each component uniform in [-v, v]");
    v("flocking_s", s.flocking_s, Range::closed(1, 3600), "s", "phase 3: flocking");
    v("settle_s", s.settle_s, Range::open_hi(0, "flocking_s"), "s",
      "metrics and discriminator windows start this long into flocking");
    v("physics_hz", s.physics_hz, Range::closed(10, 10000), "Hz", "Bullet fixed step rate");
    v("control_hz", s.control_hz, Range::closed(1, "physics_hz"), "Hz", "controller rate");
    v("sample_hz", s.sample_hz, Range::closed(0.1, "physics_hz"), "Hz", "trajectory sampling for metrics and CSV");
    v("lattice_spacing_m", s.lattice_spacing_m, Range::open_lo(0, 100), "m",
      "initial lattice spacing, times the gene `spread`");
    v("sensing_range_m", s.sensing_range_m, Range::open_lo(0, 1000), "m",
      "proximity-graph range for the connectivity metric");
    v("robot", s.robot, "the velocity-tracking quadcopter stand-in");
    v("noise", s.noise, "Gaussian noise, seeded from the flight seed");
  }
};

// `objective` section: F = b·m, P, Υ (docs/design.md "Objective").
struct ObjectiveConfig {
  // b; the defaults reproduce the reference (its terms / 2).
  std::vector<double> weights{-0.5, 5.0, 0.5, 0.5, 0.5, 0.5, 0.0005, 1.0, 5.0};
  double spacing_min_m = 1.0;
  double spacing_max_m = 3.0;
  double speed_target_mps = 2.0;
  double speed_floor_mps = 0.5;  // the reference: 0.1; see docs/experiment-file.md
  double speed_floor_penalty = 4.0;
  double alignment_epsilon = 1e-3;
  double kappa = 1.0;
  double beta = 0.5;
  double gamma = 1.0;

  template <class Self, class V>
  static void visit(Self& s, V& v) {
    // |b_i| <= 1e6 keeps F finite for every flight a simulator can fly (docs/experiment-file.md "objective").
    v("weights", s.weights, Count::exactly(9).each_within(1e6), "", "b, one weight per metric");
    v("spacing_min_m", s.spacing_min_m, Range::closed(0, 1000), "m", "no spacing penalty strictly inside (min, max)");
    v("spacing_max_m", s.spacing_max_m, Range::closed("spacing_min_m", 1000), "m", "");
    v("speed_target_mps", s.speed_target_mps, Range::open_lo(0, 100), "m/s", "no speed penalty above this");
    v("speed_floor_mps", s.speed_floor_mps, Range::open_hi(0, "speed_target_mps"), "m/s",
      "below this the penalty is speed_floor_penalty");
    v("speed_floor_penalty", s.speed_floor_penalty, Range::closed(0, 1e6), "", "");
    v("alignment_epsilon", s.alignment_epsilon, Range::open_lo(0, 1), "m/s", "ε in φa's norms");
    v("kappa", s.kappa, Range::closed(-1e9, 1e9), "", "κ: privacy counts only when F < κ");
    v("beta", s.beta, Range::closed(0, 1), "", "β in Υ = β F + (1 - β) P");
    v("gamma", s.gamma, Range::closed(1e-6, 1e6), "", "γ in P = 1 / (CE + γ); P <= 1 / γ");
  }
};

// `ga` section: pagmo sga semantics (docs/design.md "The GA").
struct GaConfig {
  int population = 10;  // even when crossover is sbx
  int generations = 50;
  Selection selection = Selection::truncated;
  int selection_param = 3;
  Crossover crossover = Crossover::single_point;
  double crossover_probability = 0.9;
  double eta_c = 1.0;
  Mutation mutation = Mutation::uniform;
  double mutation_probability = 0.02;
  double eta_m = 1.0;
  bool rescore_parents = false;

  template <class Self, class V>
  static void visit(Self& s, V& v) {
    v("population", s.population, Range::closed(2, 10000), "", "M");
    v("generations", s.generations, Range::closed(0, 100000), "", "");
    v("selection", s.selection, AnyValue{}, "", "");
    v("selection_param", s.selection_param, Range::closed(1, "population"), "",
      "truncation: how many of the best; tournament: its size");
    v("crossover", s.crossover, AnyValue{}, "", "single-point or simulated binary crossover");
    v("crossover_probability", s.crossover_probability, Range::closed(0, 1), "", "per consecutive pair");
    v("eta_c", s.eta_c, Range::closed(1, 100), "", "SBX distribution index");
    v("mutation", s.mutation, AnyValue{}, "", "");
    v("mutation_probability", s.mutation_probability, Range::closed(0, 1), "", "per gene");
    v("eta_m", s.eta_m, Range::closed(1, 100), "", "polynomial mutation distribution index");
    v("rescore_parents", s.rescore_parents, AnyValue{}, "",
      "re-score parents against the current discriminator from their stored windows");
  }
};

// `discriminator` section: windows, network, optimiser, training-set rule.
struct DiscriminatorConfig {
  double window_s = 5.0;  // fits in flocking_s - settle_s
  double rate_hz = 2.0;   // divides physics_hz; window_s x rate_hz whole
  DiscriminatorArchitecture architecture = DiscriminatorArchitecture::cnn;
  ObservationOrder observation_order = ObservationOrder::index;
  int conv_channels = 16;  // cnn
  int hidden = 512;        // cnn
  int set_hidden = 64;     // set
  double dropout = 0.5;
  double learning_rate = 0.025;
  double momentum = 0.9;
  double weight_decay = 3e-4;
  double grad_clip = 5.0;
  int batch_size = 64;
  int train_flights = 100;
  double train_f_threshold = 500.0;
  int epochs_per_generation = 1;

  // Samples per window, C = W f_D + 1 (inclusive ends).
  int samples_per_window() const;

  template <class Self, class V>
  static void visit(Self& s, V& v) {
    v("window_s", s.window_s, Range::closed(0.5, 600), "s", "W");
    // >= 0.01 Hz: a flight's observation stride, physics_hz / f_D steps, stays small.
    v("rate_hz", s.rate_hz, Range::closed(0.01, 100), "Hz", "f_D; a window holds C = W f_D + 1 samples");
    v("architecture", s.architecture, AnyValue{}, "",
      "cnn: the paper's network over the robots in index order; set: a permutation-equivariant network");
    v("observation_order", s.observation_order, AnyValue{}, "",
      "index: the robots in index order; shuffled: each window's robots in a random order");
    v("conv_channels", s.conv_channels, Range::closed(1, 1024), "", "cnn");
    v("hidden", s.hidden, Range::closed(1, 65536), "", "cnn: fc1 width");
    v("set_hidden", s.set_hidden, Range::closed(1, 4096), "", "set: width of the per-robot encoder and score layers");
    v("dropout", s.dropout, Range::open_hi(0, 1), "", "");
    v("learning_rate", s.learning_rate, Range::open_lo(0, 10), "", "SGD");
    v("momentum", s.momentum, Range::open_hi(0, 1), "", "");
    v("weight_decay", s.weight_decay, Range::closed(0, 1), "", "added to the gradient");
    v("grad_clip", s.grad_clip, Range::open_lo(0, 1e6), "", "global L2 norm");
    v("batch_size", s.batch_size, Range::closed(1, 100000), "", "");
    v("train_flights", s.train_flights, Range::closed(1, 1e6), "",
      "K: train on windows of the K most recent qualifying flights");
    v("train_f_threshold", s.train_f_threshold, Range::closed(-1e12, 1e12), "", "a flight qualifies when F <= this");
    v("epochs_per_generation", s.epochs_per_generation, Range::closed(0, 1000), "", "");
  }
};

// pretrain.controller: the range each gene of a pretraining flight is drawn
// from (uniformly, per flight): the hand-tuned controller varied as the
// reference's pretraining data collection varies it.
struct PretrainController {
  std::vector<double> spread{1.0, 1.0};
  std::vector<double> omega{0.5, 1.0};
  std::vector<double> leader_sep_weight{0.2, 0.4};
  std::vector<double> leader_ali_weight{0.6, 0.8};
  std::vector<double> leader_coh_weight{0.6, 1.2};
  std::vector<double> leader_sep_cutoff_m{2.0, 4.0};
  std::vector<double> leader_ali_radius_m{7.0, 13.0};
  std::vector<double> leader_coh_radius_m{15.0, 21.0};
  std::vector<double> sep_weight{1.1, 1.3};
  std::vector<double> ali_weight{0.9, 1.1};
  std::vector<double> coh_weight{0.65, 0.85};
  std::vector<double> sep_cutoff_m{2.0, 4.0};
  std::vector<double> ali_radius_m{10.0, 16.0};
  std::vector<double> coh_radius_m{17.0, 23.0};

  template <class Self, class V>
  static void visit(Self& s, V& v) {
    v("spread", s.spread, Interval{0.5, 10}, "", "formation spacing multiplier");
    v("omega", s.omega, Interval{0, 10}, "m/s", "ω, the leader's trajectory-following speed");
    v("leader_sep_weight", s.leader_sep_weight, Interval{0, 10}, "", "");
    v("leader_ali_weight", s.leader_ali_weight, Interval{0, 10}, "", "");
    v("leader_coh_weight", s.leader_coh_weight, Interval{0, 10}, "", "");
    v("leader_sep_cutoff_m", s.leader_sep_cutoff_m, Interval{0, 1000}, "m", "");
    v("leader_ali_radius_m", s.leader_ali_radius_m, Interval{0, 1000}, "m", "");
    v("leader_coh_radius_m", s.leader_coh_radius_m, Interval{0, 1000}, "m", "");
    v("sep_weight", s.sep_weight, Interval{0, 10}, "", "followers'");
    v("ali_weight", s.ali_weight, Interval{0, 10}, "", "followers'");
    v("coh_weight", s.coh_weight, Interval{0, 10}, "", "followers'");
    v("sep_cutoff_m", s.sep_cutoff_m, Interval{0, 1000}, "m", "followers'");
    v("ali_radius_m", s.ali_radius_m, Interval{0, 1000}, "m", "followers'");
    v("coh_radius_m", s.coh_radius_m, Interval{0, 1000}, "m", "followers'");
  }
};

// pretrain.trajectory_shape: the range each trajectory-shape value of a
// pretraining flight is drawn from (uniformly, per flight).
struct PretrainShape {
  std::vector<double> sine_amplitude_m{2.5, 7.5};
  std::vector<double> sine_period_ratio_m{5.0, 10.0};
  std::vector<double> chevron_period_m{30.0, 60.0};
  std::vector<double> chevron_half_width_m{2.5, 7.5};

  template <class Self, class V>
  static void visit(Self& s, V& v) {
    v("sine_amplitude_m", s.sine_amplitude_m, Interval{0.01, 100}, "m", "");
    v("sine_period_ratio_m", s.sine_period_ratio_m, Interval{0.01, 1000}, "m", "");
    v("chevron_period_m", s.chevron_period_m, Interval{0.01, 10000}, "m", "");
    v("chevron_half_width_m", s.chevron_half_width_m, Interval{0.01, 1000}, "m", "");
  }
};

// `pretrain` section: the discriminator's pretraining before generation 1, on
// flights of the hand-tuned controller varied per flight.
struct PretrainConfig {
  int flights = 1000;
  int epochs = 150;
  double test_fraction = 0.3;
  std::vector<TrajectoryKind> trajectories{TrajectoryKind::line, TrajectoryKind::sine, TrajectoryKind::chevron};
  PretrainLeader leader = PretrainLeader::uniform;
  int windows_per_flight = 3;  // 0 = every window
  LearningRateSchedule schedule = LearningRateSchedule::cosine;
  double min_learning_rate = 0.001;
  PretrainController controller;
  PretrainShape trajectory_shape;
  std::string weights;  // "" = pretrain

  template <class Self, class V>
  static void visit(Self& s, V& v) {
    v("flights", s.flights, Range::closed(0, 1e6), "", "pretraining flights");
    v("epochs", s.epochs, Range::closed(0, 1e6), "", "");
    v("test_fraction", s.test_fraction, Range::open_hi(0, 1), "",
      "held-out share of flights (whole flights) for the reported accuracy");
    v("trajectories", s.trajectories, Count::at_least(1), "", "classes the pretraining flights cycle through");
    v("leader", s.leader, AnyValue{}, "",
      "uniform: the leader's robot index is uniform over the N robots; position: from uniform genes leader_x, leader_y");
    v("windows_per_flight", s.windows_per_flight, Range::closed(0, 1e6), "",
      "training windows per flight, at random starts (0: every disjoint window)");
    v("schedule", s.schedule, AnyValue{}, "", "the learning rate over the epochs");
    v("min_learning_rate", s.min_learning_rate, Range::open_lo(0, 10), "", "cosine: the rate of the last epoch, at most discriminator.learning_rate");
    v("controller", s.controller, "per-flight controller ranges");
    v("trajectory_shape", s.trajectory_shape, "per-flight trajectory-shape ranges");
    v("weights", s.weights, Path{}, "", "start from this weights file instead of pretraining");
  }
};

// `cluster` section: DDS settings.
struct ClusterConfig {
  int domain = 73;
  std::string profile;  // "" = $FASTRTPS_DEFAULT_PROFILES_FILE, else loopback-only
  double task_timeout_factor = 2.0;
  double task_timeout_min_s = 30.0;
  int max_attempts = 3;
  double lease_s = 3.0;

  template <class Self, class V>
  static void visit(Self& s, V& v) {
    v("domain", s.domain, Range::closed(1, 232), "", "DDS domain (never 0)");
    v("profile", s.profile, Path{}, "", "Fast DDS XML profile");
    v("task_timeout_factor", s.task_timeout_factor, Range::closed(1, 1000), "",
      "a task's deadline is this x its expected wall time");
    v("task_timeout_min_s", s.task_timeout_min_s, Range::closed(1, 1e6), "s", "but never shorter than this");
    v("max_attempts", s.max_attempts, Range::closed(1, 100), "", "workers a task may fail on before it is recorded failed");
    v("lease_s", s.lease_s, Range::closed(0.5, 600), "s", "worker liveliness lease");
  }
};

// A whole experiment file, defaults filled in.
struct Experiment {
  std::string name = "experiment";
  std::uint64_t seed = 1;
  FlightConfig flight;
  ObjectiveConfig objective;
  GaConfig ga;
  DiscriminatorConfig discriminator;
  PretrainConfig pretrain;
  ClusterConfig cluster;

  template <class Self, class V>
  static void visit(Self& s, V& v) {
    v("name", s.name, NonEmpty{}, "", "shown by the monitor and in logs");
    v("seed", s.seed, AnyValue{}, "", "the run seed: every other seed derives from it");
    v("flight", s.flight, "one flight's world");
    v("objective", s.objective, "F, P, Υ");
    v("ga", s.ga, "genetic algorithm");
    v("discriminator", s.discriminator, "adversary network and its training");
    v("pretrain", s.pretrain, "discriminator pretraining");
    v("cluster", s.cluster, "DDS settings");
  }
};

// ---------------------------------------------------------------------------

// JSON text as experiment files and flight specs must be: valid JSON, nested
// at most 64 deep, every number within a double's range, no object with a key
// twice. Throws ConfigError naming the JSON path of the fault (`path` is the
// text's own, "" for a whole experiment) and, for a syntax error or a number
// out of range, its line and column.
nlohmann::json parse_json_strict(std::string_view text, const std::string& path = "");
// Parses and validates an experiment. Every key is optional; unknown keys,
// wrong types and out-of-range values throw ConfigError naming the JSON path.
Experiment parse_experiment(const nlohmann::json& j);
// parse_json_strict, then parse_experiment (Path keys are left as written).
Experiment parse_experiment_text(std::string_view text);
// Reads `path` (JSON) and parses it; ConfigError names the file on any error.
Experiment load_experiment(const std::string& path);
// The resolved experiment, every key present (parse_experiment(to_json(e)) == e).
nlohmann::json to_json(const Experiment& e);
nlohmann::json to_json(const FlightConfig& f);
nlohmann::json to_json(const GaConfig& g);
// Parses just a `flight` section (as carried in a flight task); `path` prefixes errors.
FlightConfig parse_flight(const nlohmann::json& j, const std::string& path = "flight");
// Reads a complete `ga` object as to_json(GaConfig) writes it (every key
// required; a GA checkpoint's config). Checks types only: call validate().
GaConfig ga_config_from_json(const nlohmann::json& j, const std::string& path);
// Throw ConfigError if a value is out of its range or a cross-field rule fails.
void validate(const Experiment& e);
void validate(const FlightConfig& f, const std::string& path = "flight");
void validate(const GaConfig& g);
// Throws ConfigError naming `path` unless `hz` is in discriminator.rate_hz's
// range (a flight spec's observation rate is that key's value).
void check_observation_rate(double hz, const std::string& path);
// The flights a run of `e` flies, champions' re-simulations excluded: the
// pretraining flights (none when it loads weights) and ga.population per
// generation, the initial population included.
std::uint64_t planned_flights(const Experiment& e);

}  // namespace privflock
