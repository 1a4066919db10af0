// flock-sim: simulate one flight locally and print its result as one JSON
// object (leader, statistics, metric vector m, F, timing, status), optionally
// writing the full-rate trajectory as CSV.
//
// Exit status: 0 flight ok; 1 the flight failed (the JSON says why); 2 bad
// command line, experiment file or genes (message on stderr).
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cctype>
#include <charconv>
#include <cstdio>
#include <exception>
#include <fstream>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "common/atomic_file.hpp"
#include "common/chromosome.hpp"
#include "common/cli.hpp"
#include "common/config.hpp"
#include "common/flight.hpp"
#include "common/json_codec.hpp"
#include "common/objective.hpp"
#include "worker/simulator.hpp"
#include "worker/trajectory_csv.hpp"

namespace {

using nlohmann::json;
using namespace privflock;

json stats_json(const FlightStats& s) {
  return {{"alignment_mean", s.alignment_mean},
          {"alignment_var", s.alignment_var},
          {"speed_mean_mps", s.speed_mean_mps},
          {"speed_var", s.speed_var},
          {"spacing_mean_m", s.spacing_mean_m},
          {"spacing_var", s.spacing_var},
          {"spacing_var_mean", s.spacing_var_mean},
          {"tracking_error_mean_m", s.tracking_error_mean_m},
          {"tracking_error_var", s.tracking_error_var},
          {"collisions", s.collisions},
          {"contact_steps", s.contact_steps},
          {"crashed_robots", s.crashed_robots},
          {"first_crash_s", s.first_crash_s < 0 ? json(nullptr) : json(s.first_crash_s)},
          {"leader_crashed", s.leader_crashed},
          {"min_separation_m", s.min_separation_m},
          {"connected_fraction", s.connected_fraction}};
}

struct SimOptions {
  std::string experiment_path;
  std::string genes_text;
  bool hand_tuned = false;
  bool unbounded = false;
  std::string trajectory;
  std::string seed_text;  // parsed strictly: a decimal integer in [0, 2^64)
  std::string csv_path;
  std::optional<int> robots;
  std::optional<double> leader_x;
  std::optional<double> leader_y;
  std::optional<int> leader_id;
};

// Parses the command line; nullopt to go on, else the exit code (0 after --help, 2 after an error).
std::optional<int> parse_options(int argc, char** argv, SimOptions& o) {
  CLI::App app{
      "flock-sim: simulate one privflock flight locally (no DDS) and print its result as JSON.\n"
      "The flight uses the experiment's `flight` section, its objective for F and its\n"
      "discriminator rate f_D for the observation samples."};
  app.add_option("--experiment", o.experiment_path,
                 "Experiment file (JSON); every key is optional, unknown keys are errors")
      ->required()
      ->check(CLI::ExistingFile);
  auto* genes_opt = app.add_option(
      "--genes", o.genes_text,
      "Controller to fly: a JSON array of the 16 genes in schema order (spread, leader_y, "
      "leader_x, omega, leader sep/ali/coh weights, leader sep cut-off, leader ali/coh radii, "
      "follower sep/ali/coh weights, follower sep cut-off, follower ali/coh radii); checked "
      "against the GA's bounds unless --unbounded");
  auto* hand_opt = app.add_flag("--hand-tuned", o.hand_tuned, "Fly the paper's hand-tuned controller (the default)");
  genes_opt->excludes(hand_opt);
  app.add_flag("--unbounded", o.unbounded, "Accept --genes outside the GA's bounds (still finite, 16 values)");
  app.add_option("--trajectory", o.trajectory, "Leader's reference trajectory; overrides flight.trajectory")
      ->check(CLI::IsMember({"line", "sine", "chevron"}));
  app.add_option("--seed", o.seed_text,
                 "Flight seed, an integer in [0, 2^64) (altitudes, initial velocities, noise); default: the "
                 "experiment's seed");
  app.add_option("--csv", o.csv_path,
                 "Write the full-rate trajectory (flight.sample_hz, whole flight) to this CSV file: "
                 "t,robot,x,y,z,vx,vy,vz,is_leader,crashed,tracking_error");
  app.add_option("--robots", o.robots, "Number of robots N; overrides flight.robots")->check(CLI::Range(2, 1000));
  app.add_option("--leader-x", o.leader_x,
                 "Leader's place along the direction of travel (x) in the formation, i_l^x in [-1, 1] (default 0); overrides gene 2")
      ->check(CLI::Range(-1.0, 1.0));
  app.add_option("--leader-y", o.leader_y,
                 "Leader's place across the direction of travel (y) in the formation, i_l^y in [-1, 1] (default 0); overrides gene 1")
      ->check(CLI::Range(-1.0, 1.0));
  app.add_option("--leader-id", o.leader_id,
                 "The leader's robot index, in [0, N) (as pretraining draws it); overrides the genes' leader place")
      ->check(CLI::NonNegativeNumber);
  if (const int code = parse_command_line(app, argc, argv); code >= 0) return code;
  return std::nullopt;
}

// A decimal seed in [0, 2^64); ConfigError naming --seed otherwise (no sign, no wrap-around, no saturation).
std::uint64_t parse_seed(const std::string& text) {
  std::uint64_t v = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, v);
  if (text.empty() || !std::isdigit(static_cast<unsigned char>(text[0])) || ec != std::errc() || ptr != end)
    throw ConfigError("--seed must be an integer in [0, 18446744073709551615], got \"" + text + "\"");
  return v;
}

std::vector<double> parse_genes(const std::string& text) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    throw ConfigError(std::string("--genes is not valid JSON: ") + e.what());
  }
  if (!j.is_array()) throw ConfigError("--genes must be a JSON array of 16 numbers");
  std::vector<double> v;
  for (const json& x : j) {
    if (!x.is_number()) throw ConfigError("--genes must contain only numbers, got " + x.dump());
    v.push_back(x.get<double>());
  }
  return v;
}

// The flight the options describe; throws ConfigError (or another std::exception) naming the bad input.
FlightSpec make_spec(const SimOptions& o, Experiment& experiment) {
  FlightSpec spec;
  experiment = load_experiment(o.experiment_path);
  spec.flight = experiment.flight;
  if (!o.trajectory.empty()) spec.flight.trajectory = trajectory_from_string(o.trajectory, "--trajectory");
  if (o.robots) spec.flight.robots = *o.robots;
  validate(spec.flight);
  if (!o.genes_text.empty()) {
    const std::vector<double> v = parse_genes(o.genes_text);
    spec.genes = o.unbounded ? genes_from_vector_unbounded(v) : genes_from_vector(v);
  } else {
    spec.genes = hand_tuned_genes(0.0, 0.0);
  }
  if (o.leader_x) spec.genes.leader_x = *o.leader_x;
  if (o.leader_y) spec.genes.leader_y = *o.leader_y;
  if (o.leader_id) {
    if (*o.leader_id >= spec.flight.robots)
      throw ConfigError("--leader-id must be in [0, " + std::to_string(spec.flight.robots - 1) + "], got " +
                        std::to_string(*o.leader_id));
    spec.leader_id = *o.leader_id;
  }
  spec.observation_hz = experiment.discriminator.rate_hz;
  spec.seed = o.seed_text.empty() ? experiment.seed : parse_seed(o.seed_text);
  return spec;
}

json result_json(const FlightSpec& spec, const FlightResult& r, const Experiment& experiment) {
  const FlightConfig& f = spec.flight;
  const double simulated_s = f.climb_s + f.random_velocity_s + f.flocking_s;
  json out;
  out["status"] = r.status == FlightStatus::ok ? "ok" : "error";
  out["error"] = r.error;
  out["experiment"] = experiment.name;
  out["seed"] = spec.seed;
  out["robots"] = r.robots;
  out["trajectory"] = to_string(f.trajectory);
  out["genes"] = to_vector(spec.genes);
  out["leader_id"] = r.leader_id;
  out["observation_samples"] = r.observation_samples;
  out["simulated_s"] = simulated_s;
  out["wall_time_s"] = r.wall_time_s;
  out["real_time_factor"] = r.wall_time_s > 0 ? simulated_s / r.wall_time_s : 0.0;
  if (r.status != FlightStatus::ok) return out;
  json stats = stats_json(r.stats);
  for (auto& [key, value] : stats.items())
    if (value.is_number_float()) value = number_or_null(value.get<double>());
  out["stats"] = stats;
  const MetricVector m = metric_vector(r.stats, experiment.objective);
  json mj = json::object();
  json mv = json::array();
  for (std::size_t k = 0; k < m.size(); ++k) {
    mj[kMetricNames[k]] = number_or_null(m[k]);
    mv.push_back(number_or_null(m[k]));
  }
  out["m"] = mv;
  out["metrics"] = mj;
  out["F"] = number_or_null(flocking_loss(m, experiment.objective));
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  SimOptions o;
  if (const auto code = parse_options(argc, argv, o)) return *code;
  FlightSpec spec;
  Experiment experiment;
  try {
    spec = make_spec(o, experiment);
  } catch (const std::exception& e) {
    std::cerr << "flock-sim: " << e.what() << "\n";
    return 2;
  }
  FlightTrace trace;
  const FlightResult r = simulate_flight(spec, o.csv_path.empty() ? nullptr : &trace);
  json out = result_json(spec, r, experiment);
  int code = r.status == FlightStatus::ok ? 0 : 1;
  if (!o.csv_path.empty() && r.status == FlightStatus::ok) {
    try {
      write_file_atomic(o.csv_path, trajectory_csv(trace));
      out["csv"] = o.csv_path;
    } catch (const std::exception& e) {
      std::cerr << "flock-sim: " << e.what() << "\n";
      code = 2;
    }
  }
  std::cout << out.dump(2) << std::endl;
  return code;
}
