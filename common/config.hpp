// Experiment configuration: typed structs for every section of an experiment
// file, with DESIGN.md's defaults in-class, and the JSON reader/writer.
//
// Units are SI and appear in field names (`_s`, `_hz`, `_m`, `_mps`, `_mps2`).
// Each field's comment gives its JSON key (relative to its section), unit and
// allowed range; docs/experiment-file.md lists the same for users.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

namespace privflock {

// Thrown for any invalid experiment file or value. what() names the JSON path
// (e.g. "flight.robots") and the allowed range or the bad value.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class TrajectoryKind { line, sine, chevron };

// "line" / "sine" / "chevron".
const char* to_string(TrajectoryKind kind);
// Throws ConfigError naming `path` for an unknown name.
TrajectoryKind trajectory_from_string(const std::string& name, const std::string& path);

// flight.trajectory_shape: geometry of the leader's reference trajectories.
struct TrajectoryShape {
  double sine_amplitude_m = 5.0;    // sine_amplitude_m, y = A sin(x / period_ratio), (0, 100]
  double sine_period_ratio_m = 10.0;  // sine_period_ratio_m, (0, 1000]
  double chevron_period_m = 60.0;   // chevron_period_m, zig-zag period along x, (0, 10000]
  double chevron_half_width_m = 5.0;  // chevron_half_width_m, one-sided width, (0, 1000]
  double lookahead_m = 0.5;         // lookahead_m, look-ahead distance along x, (0, 100]
};

// flight.robot: the velocity-tracking quadcopter stand-in (AirSim generic quad).
struct RobotModel {
  double mass_kg = 1.0;                  // mass_kg, (0, 100]
  double radius_m = 0.25;                // radius_m, collision sphere radius, (0, 5]
  double max_speed_mps = 6.0;            // max_speed_mps, commanded speed limit, (0, 100]
  double max_accel_mps2 = 6.3;           // max_accel_mps2, horizontal accel limit, (0, 100]
  double max_vertical_accel_mps2 = 6.3;  // max_vertical_accel_mps2, (0, 100]
  double velocity_gain_per_s = 4.0;      // velocity_gain_per_s, a = k (v_cmd - v), (0, 1000]
  double drag_per_s = 0.1;               // drag_per_s, linear drag F = -c m v, [0, 100]
  bool drag_feedforward = true;          // drag_feedforward, the velocity controller adds c v_cmd
                                         // to a, so it reaches v_cmd with no steady-state error
};

// flight.noise: Gaussian noise, seeded from the flight seed; off by default.
struct NoiseConfig {
  double observation_std_m = 0.0;    // observation_std_m, on positions robots see, [0, 10]
  double actuation_std_mps = 0.0;    // actuation_std_mps, on commanded velocities, [0, 10]
};

// `flight` section: one flight's world, phases and rates.
struct FlightConfig {
  int robots = 9;                          // robots, N, [2, 1000]
  TrajectoryKind trajectory = TrajectoryKind::sine;  // trajectory, "line"|"sine"|"chevron"
  TrajectoryShape trajectory_shape;        // trajectory_shape
  double climb_s = 3.0;                    // climb_s, climb to random altitudes, [0, 60]
  double min_altitude_m = 6.0;             // min_altitude_m, [0.5, 1000]
  double max_altitude_m = 12.0;            // max_altitude_m, [min_altitude_m, 1000]
  double random_velocity_s = 3.0;          // random_velocity_s, [0, 60]
  double random_velocity_mps = 0.5;        // random_velocity_mps, uniform in [-v, v]^3, [0, 10]
  double flocking_s = 180.0;               // flocking_s, [1, 3600]
  double settle_s = 60.0;                  // settle_s, metrics/windows cut-off, [0, flocking_s)
  double physics_hz = 240.0;               // physics_hz, [10, 10000]
  double control_hz = 20.0;                // control_hz, divides physics_hz, [1, physics_hz]
  double sample_hz = 10.0;                 // sample_hz, metrics sampling, divides physics_hz
  double lattice_spacing_m = 4.0;          // lattice_spacing_m, times gene `spread`, (0, 100]
  double sensing_range_m = 10.0;           // sensing_range_m, connectivity graph, (0, 1000]
  RobotModel robot;                        // robot
  NoiseConfig noise;                       // noise
};

// `objective` section: F = b·m, P, Υ (DESIGN.md "Objective").
struct ObjectiveConfig {
  // weights, b, 9 finite numbers; defaults reproduce the reference (its terms / 2).
  std::vector<double> weights{-0.5, 5.0, 0.5, 0.5, 0.5, 0.5, 0.0005, 1.0, 5.0};
  double spacing_min_m = 1.0;         // spacing_min_m, [0, spacing_max_m]
  double spacing_max_m = 3.0;         // spacing_max_m
  double speed_target_mps = 2.0;      // speed_target_mps, no penalty above, (0, 100]
  double speed_floor_mps = 0.1;       // speed_floor_mps, below: speed_floor_penalty, [0, target)
  double speed_floor_penalty = 4.0;   // speed_floor_penalty, [0, 1e6]
  double alignment_epsilon = 1e-3;    // alignment_epsilon, ε in φa's norms, (0, 1]
  double kappa = 1.0;                 // kappa, κ: privacy counts only when F < κ, finite
  double beta = 0.5;                  // beta, β in Υ = β F + (1-β) P, [0, 1]
  double gamma = 1.0;                 // gamma, γ in P = 1 / (CE + γ), (0, 1e6]
};

enum class Selection { truncated, tournament };
enum class Crossover { single_point, sbx };
enum class Mutation { uniform, polynomial };

// `ga` section: pagmo sga semantics (DESIGN.md "GA").
struct GaConfig {
  int population = 10;              // population, M, [2, 10000]
  int generations = 50;             // generations, [0, 100000]
  Selection selection = Selection::truncated;  // selection, "truncated"|"tournament"
  int selection_param = 3;          // selection_param, truncation count or tournament size, [1, population]
  Crossover crossover = Crossover::single_point;  // crossover, "single"|"sbx"
  double crossover_probability = 0.9;   // crossover_probability, [0, 1]
  double eta_c = 1.0;               // eta_c, SBX distribution index, [1, 100]
  Mutation mutation = Mutation::uniform;  // mutation, "uniform"|"polynomial"
  double mutation_probability = 0.02;  // mutation_probability, per gene, [0, 1]
  double eta_m = 1.0;               // eta_m, polynomial mutation index, [1, 100]
  bool rescore_parents = false;     // rescore_parents
};

// `discriminator` section: windows, network, optimiser, training-set rule.
struct DiscriminatorConfig {
  double window_s = 5.0;            // window_s, W, [0.5, 600]
  double rate_hz = 2.0;             // rate_hz, f_D, physics_hz / rate_hz integral, (0, 100]
  int conv_channels = 16;           // conv_channels, [1, 1024]
  int hidden = 512;                 // hidden, [1, 65536]
  double dropout = 0.5;             // dropout, [0, 1)
  double learning_rate = 0.025;     // learning_rate, (0, 10]
  double momentum = 0.9;            // momentum, [0, 1)
  double weight_decay = 3e-4;       // weight_decay, [0, 1]
  double grad_clip = 5.0;           // grad_clip, global L2 norm, (0, 1e6]
  int batch_size = 64;              // batch_size, [1, 100000]
  int train_flights = 100;          // train_flights, K most recent qualifying flights, [1, 1e6]
  double train_f_threshold = 500.0; // train_f_threshold, a flight qualifies when F <= this
  int epochs_per_generation = 1;    // epochs_per_generation, [0, 1000]

  // Samples per window, C = W f_D + 1 (inclusive ends).
  int samples_per_window() const;
};

// `pretrain` section: hand-tuned flights and epochs before generation 1.
struct PretrainConfig {
  int flights = 100;                // flights, [0, 1e6]
  int epochs = 150;                 // epochs, [0, 1e6]
  double test_fraction = 0.2;       // test_fraction, held-out share of flights, [0, 1)
  std::vector<TrajectoryKind> trajectories{TrajectoryKind::line, TrajectoryKind::sine,
                                           TrajectoryKind::chevron};  // trajectories, non-empty
  std::string weights;              // weights, a weights file to start from instead ("" = train)
};

// `cluster` section: DDS settings.
struct ClusterConfig {
  int domain = 73;                  // domain, [1, 232] (never 0)
  std::string profile;              // profile, Fast DDS XML file ("" = built-in loopback)
  double task_timeout_factor = 2.0; // task_timeout_factor, deadline = factor x expected wall time, [1, 1000]
  double task_timeout_min_s = 30.0; // task_timeout_min_s, [1, 1e6]
  int max_attempts = 3;             // max_attempts, [1, 100]
  double lease_s = 3.0;             // lease_s, worker liveliness lease, [0.5, 600]
};

// A whole experiment file, defaults filled in.
struct Experiment {
  std::string name = "experiment";  // name, non-empty
  std::uint64_t seed = 1;           // seed, run seed
  FlightConfig flight;
  ObjectiveConfig objective;
  GaConfig ga;
  DiscriminatorConfig discriminator;
  PretrainConfig pretrain;
  ClusterConfig cluster;
};

// Parses and validates an experiment. Every key is optional; unknown keys,
// wrong types and out-of-range values throw ConfigError naming the JSON path.
Experiment parse_experiment(const nlohmann::json& j);
// Reads `path` (JSON) and parses it; ConfigError names the file on any error.
Experiment load_experiment(const std::string& path);
// The resolved experiment, every key present (parse_experiment(to_json(e)) == e).
nlohmann::json to_json(const Experiment& e);
nlohmann::json to_json(const FlightConfig& f);
// Parses just a `flight` section (as carried in a flight task); `path` prefixes errors.
FlightConfig parse_flight(const nlohmann::json& j, const std::string& path = "flight");
// Throws ConfigError if the config's cross-field constraints fail.
void validate(const Experiment& e);
void validate(const FlightConfig& f, const std::string& path = "flight");

}  // namespace privflock
