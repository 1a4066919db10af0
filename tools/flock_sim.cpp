// flock-sim: simulate one flight locally and print its result as one JSON
// object (leader, statistics, metric vector m, F, timing, status), optionally
// writing the full-rate trajectory as CSV.
//
// Exit status: 0 flight ok; 1 the flight failed (the JSON says why); 2 bad
// command line, experiment file or genes (message on stderr).
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <exception>
#include <fstream>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "common/atomic_file.hpp"
#include "common/chromosome.hpp"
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
          {"min_separation_m", s.min_separation_m},
          {"connected_fraction", s.connected_fraction}};
}


}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "flock-sim: simulate one privflock flight locally (no DDS) and print its result as JSON.\n"
      "The flight uses the experiment's `flight` section, its objective for F and its\n"
      "discriminator rate f_D for the observation samples."};
  std::string experiment_path;
  std::string genes_text;
  bool hand_tuned = false;
  bool unbounded = false;
  std::string trajectory;
  std::optional<std::uint64_t> seed;
  std::string csv_path;
  std::optional<int> robots;
  std::optional<double> leader_x;
  std::optional<double> leader_y;

  app.add_option("--experiment", experiment_path,
                 "Experiment file (JSON); every key is optional, unknown keys are errors")
      ->required()
      ->check(CLI::ExistingFile);
  auto* genes_opt = app.add_option(
      "--genes", genes_text,
      "Controller to fly: a JSON array of the 16 genes in schema order (spread, leader_x, "
      "leader_y, omega, leader sep/ali/coh weights, leader sep cut-off, leader ali/coh radii, "
      "follower sep/ali/coh weights, follower sep cut-off, follower ali/coh radii); checked "
      "against the GA's bounds unless --unbounded");
  auto* hand_opt = app.add_flag("--hand-tuned", hand_tuned,
                                "Fly the paper's hand-tuned controller (the default)");
  genes_opt->excludes(hand_opt);
  app.add_flag("--unbounded", unbounded,
               "Accept --genes outside the GA's bounds (still finite, 16 values)");
  app.add_option("--trajectory", trajectory,
                 "Leader's reference trajectory; overrides flight.trajectory")
      ->check(CLI::IsMember({"line", "sine", "chevron"}));
  app.add_option(
      "--seed", seed,
      "Flight seed (altitudes, initial velocities, noise); default: the experiment's seed");
  app.add_option(
      "--csv", csv_path,
      "Write the full-rate trajectory (flight.sample_hz, whole flight) to this CSV file: "
      "t,robot,x,y,z,vx,vy,vz,is_leader,tracking_error");
  app.add_option("--robots", robots, "Number of robots N; overrides flight.robots")
      ->check(CLI::Range(2, 1000));
  app.add_option("--leader-x", leader_x,
                 "Leader's position in the formation, i_l^x in [-1, 1] (default 0); overrides the "
                 "gene")
      ->check(CLI::Range(-1.0, 1.0));
  app.add_option("--leader-y", leader_y,
                 "Leader's position in the formation, i_l^y in [-1, 1] (default 0); overrides the "
                 "gene")
      ->check(CLI::Range(-1.0, 1.0));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);  // prints help / the error
    return rc == 0 ? 0 : 2;
  }

  FlightSpec spec;
  Experiment experiment;
  try {
    experiment = load_experiment(experiment_path);
    spec.flight = experiment.flight;
    if (!trajectory.empty())
      spec.flight.trajectory = trajectory_from_string(trajectory, "--trajectory");
    if (robots) spec.flight.robots = *robots;
    validate(spec.flight);
    if (!genes_text.empty()) {
      json j;
      try {
        j = json::parse(genes_text);
      } catch (const json::exception& e) {
        throw ConfigError(std::string("--genes is not valid JSON: ") + e.what());
      }
      if (!j.is_array()) throw ConfigError("--genes must be a JSON array of 16 numbers");
      std::vector<double> v;
      for (const json& x : j) {
        if (!x.is_number()) throw ConfigError("--genes must contain only numbers, got " + x.dump());
        v.push_back(x.get<double>());
      }
      spec.genes = unbounded ? genes_from_vector_unbounded(v) : genes_from_vector(v);
    } else {
      spec.genes = hand_tuned_genes(0.0, 0.0);
    }
    if (leader_x) spec.genes.leader_x = *leader_x;
    if (leader_y) spec.genes.leader_y = *leader_y;
    spec.observation_hz = experiment.discriminator.rate_hz;
    spec.seed = seed.value_or(experiment.seed);
  } catch (const std::exception& e) {
    std::cerr << "flock-sim: " << e.what() << "\n";
    return 2;
  }

  FlightTrace trace;
  const FlightResult r = simulate_flight(spec, csv_path.empty() ? nullptr : &trace);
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
  if (r.status == FlightStatus::ok) {
    json stats = stats_json(r.stats);
    for (auto& [key, value] : stats.items()) {
      if (value.is_number_float()) value = number_or_null(value.get<double>());
    }
    out["stats"] = stats;
    const MetricVector m = metric_vector(r.stats, experiment.objective);
    json mj = json::object();
    json mv = json::array();
    for (int k = 0; k < kMetricCount; ++k) {
      mj[kMetricNames[static_cast<std::size_t>(k)]] = number_or_null(m[static_cast<std::size_t>(k)]);
      mv.push_back(number_or_null(m[static_cast<std::size_t>(k)]));
    }
    out["m"] = mv;
    out["metrics"] = mj;
    out["F"] = number_or_null(flocking_loss(m, experiment.objective));
  }
  int code = r.status == FlightStatus::ok ? 0 : 1;
  if (!csv_path.empty() && r.status == FlightStatus::ok) {
    try {
      write_file_atomic(csv_path, trajectory_csv(trace));
      out["csv"] = csv_path;
    } catch (const std::exception& e) {
      std::cerr << "flock-sim: " << e.what() << "\n";
      code = 2;
    }
  }
  std::cout << out.dump(2) << std::endl;
  return code;
}
