#include "tools/eval/run_source.hpp"

#include <filesystem>
#include <fstream>
#include <string>

#include "common/chromosome.hpp"

namespace privflock::eval {

namespace {

using nlohmann::json;
namespace fs = std::filesystem;

json read_json_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open");
  try {
    return json::parse(in);
  } catch (const json::exception& e) {
    throw InputError(path + ": not JSON (" + std::string(e.what()) + ")");
  }
}

// The last non-empty line of generations.jsonl, parsed; null without one.
json last_generation(const std::string& path) {
  std::ifstream in(path);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  if (last.empty()) return nullptr;
  try {
    return json::parse(last);
  } catch (const json::exception& e) {
    throw InputError(path + ": last line is not JSON (" + std::string(e.what()) + ")");
  }
}

Controller read_controller(const json& record, const std::string& role, const std::string& where) {
  if (!record.is_object() || !record.contains("genes") || !record["genes"].is_array())
    throw InputError(where + ": no champion genes (" + role + ")");
  Controller c;
  c.role = role;
  try {
    c.genes = record["genes"].get<std::vector<double>>();
    genes_from_vector(c.genes);
  } catch (const std::exception& e) {
    throw InputError(where + ": " + role + " genes: " + e.what());
  }
  c.recorded = record;
  c.recorded.erase("genes");
  return c;
}

// Champions and final best from summary.json or the last generation line.
void read_controllers(RunSource& run) {
  const std::string summary = run.dir + "/summary.json";
  const std::string generations = run.dir + "/generations.jsonl";
  json min_f, min_y, best;
  std::string where;
  if (fs::exists(summary)) {
    const json s = read_json_file(summary);
    where = summary;
    min_f = s.value("champion_min_F", json());
    min_y = s.value("champion_min_Y", json());
    best = s.value("best", json());
    run.champions_from = "summary.json";
  } else if (const json g = last_generation(generations); g.is_object()) {
    where = generations;
    const json champions = g.value("champions", json());
    min_f = champions.is_object() ? champions.value("min_F", json()) : json();
    min_y = champions.is_object() ? champions.value("min_Y", json()) : json();
    best = g.value("best", json());
    run.champions_from = "generations.jsonl";
  } else {
    throw InputError(run.dir + ": no champions (neither summary.json nor a line in generations.jsonl)");
  }
  run.controllers.push_back(read_controller(min_f, "min_F", where));
  run.controllers.push_back(read_controller(min_y, "min_Y", where));
  run.controllers.push_back(read_controller(best, "final_best", where));
}

// The network e's discriminator section makes, as a weights file must fit it.
std::string network_text(const Experiment& e) {
  const DiscriminatorConfig& d = e.discriminator;
  std::string text = std::string("discriminator.architecture = ") + to_string(d.architecture) +
                     ", N = flight.robots = " + std::to_string(e.flight.robots) +
                     ", C = discriminator window samples = " + std::to_string(d.samples_per_window());
  if (d.architecture == DiscriminatorArchitecture::set)
    return text + ", hidden = discriminator.set_hidden = " + std::to_string(d.set_hidden);
  return text + ", channels = discriminator.conv_channels = " + std::to_string(d.conv_channels) +
         ", hidden = discriminator.hidden = " + std::to_string(d.hidden);
}

}  // namespace

RunSource load_run(const std::string& dir) {
  if (!fs::is_directory(dir)) throw InputError(dir + ": not a run directory (no such directory)");
  RunSource run;
  run.dir = dir;
  const std::string experiment = dir + "/experiment.json";
  if (!fs::exists(experiment)) throw InputError(experiment + ": missing (not a run directory?)");
  try {
    run.experiment = load_experiment(experiment);
  } catch (const ConfigError& e) {
    throw InputError(e.what());
  }
  read_controllers(run);
  run.final_weights = dir + "/discriminator.bin";
  if (!fs::exists(run.final_weights)) throw InputError(run.final_weights + ": missing (the run's final discriminator)");
  if (fs::exists(dir + "/pretrained.bin")) run.pretrained_weights = dir + "/pretrained.bin";
  return run;
}

const Controller& controller(const RunSource& run, const std::string& role) {
  for (const auto& c : run.controllers)
    if (c.role == role) return c;
  throw std::logic_error("no controller " + role + " in " + run.dir);
}

std::unique_ptr<Adversary> load_discriminator(const Experiment& e, const std::string& path) {
  auto adversary = std::make_unique<Adversary>(e.discriminator, e.flight.robots, 0);
  try {
    adversary->load_weights(path);
  } catch (const std::exception& ex) {
    throw InputError(std::string(ex.what()) + "; the experiment has " + network_text(e));
  }
  return adversary;
}

}  // namespace privflock::eval
