// Experiment files: defaults, round trips, and errors that name the JSON path.
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "common/config.hpp"

using nlohmann::json;
using privflock::ConfigError;
using privflock::Experiment;
using privflock::parse_experiment;

namespace {

// Parses `text` and returns the ConfigError message ("" when it parsed).
std::string error_of(const std::string& text) {
  try {
    parse_experiment(json::parse(text));
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

// An empty object is a valid experiment with DESIGN.md's defaults.
TEST(Config, EmptyFileGivesDesignDefaults) {
  const Experiment e = parse_experiment(json::object());
  EXPECT_EQ(e.flight.robots, 9);
  EXPECT_EQ(e.flight.physics_hz, 240.0);
  EXPECT_EQ(e.flight.control_hz, 20.0);
  EXPECT_EQ(e.flight.sample_hz, 10.0);
  EXPECT_EQ(e.flight.flocking_s, 180.0);
  EXPECT_EQ(e.flight.settle_s, 60.0);
  EXPECT_EQ(e.flight.sensing_range_m, 10.0);
  EXPECT_EQ(e.discriminator.samples_per_window(), 11);
  EXPECT_EQ(e.ga.population, 10);
  EXPECT_EQ(e.ga.selection_param, 3);
  EXPECT_EQ(e.pretrain.epochs, 150);
  EXPECT_EQ(e.cluster.domain, 73);
  EXPECT_EQ(e.objective.weights.size(), 9u);
  EXPECT_EQ(e.objective.weights[6], 0.0005);
}

// to_json writes every key, and reading it back gives the same JSON.
TEST(Config, ResolvedJsonRoundTrips) {
  const Experiment e = parse_experiment(json::parse(R"({"name":"x","seed":7,
    "flight":{"robots":5,"trajectory":"chevron","robot":{"mass_kg":2}},
    "ga":{"selection":"tournament","crossover":"sbx","mutation":"polynomial"},
    "pretrain":{"trajectories":["line"]}})"));
  const json j = privflock::to_json(e);
  EXPECT_EQ(privflock::to_json(parse_experiment(j)), j);
  EXPECT_EQ(j["flight"]["trajectory"], "chevron");
  EXPECT_EQ(j["flight"]["robot"]["mass_kg"], 2.0);
  EXPECT_EQ(j["ga"]["crossover"], "sbx");
  EXPECT_EQ(j["seed"], 7);
}

// Unknown keys are errors that name the full path.
TEST(Config, UnknownKeyNamesPath) {
  EXPECT_NE(error_of(R"({"flight":{"robot":{"mas_kg":1}}})").find("\"flight.robot.mas_kg\""), std::string::npos);
  EXPECT_NE(error_of(R"({"fligth":{}})").find("\"fligth\""), std::string::npos);
}

// Wrong types name the path and the type found.
TEST(Config, WrongTypeNamesPath) {
  const std::string m = error_of(R"({"flight":{"robots":"nine"}})");
  EXPECT_NE(m.find("flight.robots"), std::string::npos) << m;
  EXPECT_NE(m.find("integer"), std::string::npos) << m;
  EXPECT_NE(error_of(R"({"flight":{"robots":2.5}})").find("flight.robots"), std::string::npos);
  EXPECT_NE(error_of(R"({"ga":{"rescore_parents":1}})").find("ga.rescore_parents"), std::string::npos);
  EXPECT_NE(error_of(R"({"objective":{"weights":[1,"a"]}})").find("objective.weights[1]"), std::string::npos);
  EXPECT_NE(error_of(R"({"seed":-1})").find("seed"), std::string::npos);
  EXPECT_NE(error_of(R"([1,2])").find("object"), std::string::npos);
}

// Out-of-range values name the path, the allowed range and the value.
TEST(Config, OutOfRangeNamesRangeAndValue) {
  const std::string m = error_of(R"({"flight":{"robots":1}})");
  EXPECT_NE(m.find("flight.robots must be in [2, 1000], got 1"), std::string::npos) << m;
  EXPECT_NE(error_of(R"({"objective":{"beta":1.5}})").find("objective.beta must be in [0, 1], got 1.5"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"cluster":{"domain":0}})").find("cluster.domain"), std::string::npos);
  EXPECT_NE(error_of(R"({"flight":{"settle_s":200}})").find("flight.settle_s"), std::string::npos);
  EXPECT_NE(error_of(R"({"ga":{"selection_param":11}})").find("ga.selection_param"), std::string::npos);
  EXPECT_NE(error_of(R"({"objective":{"weights":[1,2]}})").find("9 entries"), std::string::npos);
}

// Enumerations list the allowed names.
TEST(Config, BadEnumListsChoices) {
  const std::string m = error_of(R"({"ga":{"crossover":"double"}})");
  EXPECT_NE(m.find("\"single\", \"sbx\""), std::string::npos) << m;
  EXPECT_NE(error_of(R"({"flight":{"trajectory":"circle"}})").find("\"line\", \"sine\", \"chevron\""),
            std::string::npos);
}

// Rates that do not divide the physics rate are rejected.
TEST(Config, RatesMustDividePhysics) {
  EXPECT_NE(error_of(R"({"flight":{"control_hz":7}})").find("flight.control_hz"), std::string::npos);
  EXPECT_NE(error_of(R"({"discriminator":{"rate_hz":7}})").find("discriminator.rate_hz"), std::string::npos);
  EXPECT_EQ(error_of(R"({"flight":{"control_hz":40}})"), "");
}

// load_experiment names the file on a syntax error and on a missing file.
TEST(Config, LoadNamesFile) {
  const auto path = std::filesystem::temp_directory_path() / "privflock_bad_experiment.json";
  { std::ofstream(path) << "{\"name\": "; }
  try {
    privflock::load_experiment(path.string());
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("JSON"), std::string::npos);
  }
  std::filesystem::remove(path);
  EXPECT_THROW(privflock::load_experiment("/nonexistent/x.json"), ConfigError);
}

// Every shipped experiment file parses.
TEST(Config, ShippedExperimentsParse) {
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(PRIVFLOCK_SOURCE_DIR "/deploy/experiments")) {
    if (entry.path().extension() != ".json") continue;
    SCOPED_TRACE(entry.path().string());
    EXPECT_NO_THROW(privflock::load_experiment(entry.path().string()));
    ++count;
  }
  EXPECT_GE(count, 4);
}

// Files named in an experiment resolve against the experiment file's folder.
TEST(Config, RelativePathsResolveAgainstExperimentFolder) {
  const auto dir = std::filesystem::temp_directory_path() / "privflock_relpaths";
  std::filesystem::create_directories(dir);
  const auto path = dir / "e.json";
  { std::ofstream(path) << R"({"pretrain": {"weights": "w/paper.bin"}, "cluster": {"profile": "/abs/p.xml"}})"; }
  const Experiment e = privflock::load_experiment(path.string());
  EXPECT_EQ(e.pretrain.weights, (dir / "w/paper.bin").string());
  EXPECT_EQ(e.cluster.profile, "/abs/p.xml");
  std::filesystem::remove_all(dir);
}
