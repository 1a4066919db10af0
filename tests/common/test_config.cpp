// Experiment files: defaults, round trips, and errors that name the JSON path.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <type_traits>
#include <vector>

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

// Parses `text` as an experiment file's text and returns the ConfigError message ("" when it parsed).
std::string error_text(const std::string& text) {
  try {
    privflock::parse_experiment_text(text);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

// An empty object is a valid experiment with the documented defaults.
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

// The run's flight count, as every progress sample (the first "starting" one
// included) announces it: pretraining flights unless weights are loaded, then
// ga.population for the initial population and each generation.
TEST(Config, PlannedFlightsCountPretrainingAndEveryGeneration) {
  Experiment e = parse_experiment(json::parse(R"({"ga":{"population":6,"generations":8},"pretrain":{"flights":12}})"));
  EXPECT_EQ(planned_flights(e), 12u + 6u * 9u);
  e.pretrain.weights = "pretrained.bin";
  EXPECT_EQ(planned_flights(e), 6u * 9u);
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

// Objective weights are bounded by 1e6 (F stays finite) and γ by [1e-6, 1e6] (P stays finite).
TEST(Config, ObjectiveBoundsKeepScoresFinite) {
  EXPECT_NE(error_of(R"({"objective":{"weights":[1e308,1,1,1,1,1,1,1,1]}})")
                .find("objective.weights[0] must be in [-1000000, 1000000], got 1e+308"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"objective":{"weights":[1,1,1,1,1,1,1,1,-1000001]}})").find("objective.weights[8]"),
            std::string::npos);
  EXPECT_EQ(error_of(R"({"objective":{"weights":[1e6,-1e6,0,0,0,0,0,0,0]}})"), "");
  EXPECT_NE(error_of(R"({"objective":{"gamma":1e-300}})").find("objective.gamma must be in [9.9999999999999995e-07"),
            std::string::npos);
  EXPECT_EQ(error_of(R"({"objective":{"gamma":1e-6}})"), "");
}

// discriminator.rate_hz is at least 0.01 Hz: 1e-30 Hz passed every rule (any huge ratio is "whole") and
// overflowed the simulator's observation stride.
TEST(Config, ObservationRateIsBoundedBelow) {
  EXPECT_NE(error_of(R"({"discriminator":{"rate_hz":1e-30}})").find("discriminator.rate_hz must be in [0.01, 100]"),
            std::string::npos);
  EXPECT_EQ(error_of(R"({"discriminator":{"rate_hz":0.2}})"), "");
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

// A number beyond a double's range is a ConfigError naming the file, the key and where it is.
TEST(Config, NumberOverflowNamesFileKeyAndPosition) {
  const auto path = std::filesystem::temp_directory_path() / "privflock_overflow_experiment.json";
  { std::ofstream(path) << "{\"flight\": {\n  \"flocking_s\": 1e309}}"; }
  try {
    privflock::load_experiment(path.string());
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind(path.string() + ": ", 0), 0u) << m;
    EXPECT_NE(m.find("number 1e309 at flight.flocking_s is outside the range of a double (line 2, column 17)"),
              std::string::npos)
        << m;
  }
  std::filesystem::remove(path);
  EXPECT_NE(error_text(R"({"objective": {"weights": [1, 1, -1e400, 1, 1, 1, 1, 1, 1]}})")
                .find("number -1e400 at objective.weights[2] is outside"),
            std::string::npos);
  EXPECT_NE(error_text("{\"seed\": 1" + std::string(400, '0') + "}").find("at seed is outside"), std::string::npos);
}

// A key given twice in one object is an error naming the key and its path, at any depth.
TEST(Config, DuplicateKeysAreErrors) {
  EXPECT_NE(error_text(R"({"flight": {"robots": 5, "robots": 6}})").find("duplicate key \"robots\" at flight.robots"),
            std::string::npos);
  EXPECT_NE(error_text(R"({"seed": 1, "name": "a", "seed": 1})").find("duplicate key \"seed\" at seed"),
            std::string::npos);
  EXPECT_NE(error_text(R"({"flight": {"robot": {}}, "flight": {}})").find("duplicate key \"flight\" at flight"),
            std::string::npos);
  EXPECT_NE(error_text(R"({"flight": {"robot": {"mass_kg": 1, "radius_m": 0.2, "mass_kg": 2}}})")
                .find("at flight.robot.mass_kg"),
            std::string::npos);
  try {
    privflock::parse_json_strict(R"([{"a": 1}, {"b": [0, {"c": 1, "c": 2}]}])", "x");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("duplicate key \"c\" at x[1].b[1].c"), std::string::npos) << e.what();
  }
  // The same key in sibling objects is not a duplicate.
  EXPECT_EQ(error_text(R"({"flight": {"robot": {"mass_kg": 1}, "noise": {}}, "ga": {"population": 4}})"), "");
}

// Syntax errors keep nlohmann's line and column and gain the JSON path; nesting is bounded.
TEST(Config, SyntaxErrorsAndDepth) {
  const std::string m = error_text("{\"flight\": {\"robots\": 5,, }}");
  EXPECT_EQ(m.rfind("not valid JSON at flight: ", 0), 0u) << m;
  EXPECT_NE(m.find("line 1, column 25"), std::string::npos) << m;
  EXPECT_NE(error_text(std::string(64, '[') + std::string(64, ']')).find("must be an object"), std::string::npos);
  EXPECT_NE(error_text(std::string(65, '[') + std::string(65, ']')).find("nested deeper than 64 levels"),
            std::string::npos);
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

// ---------------------------------------------------------------------------
// The schema (each struct's visit) against docs/experiment-file.md.

namespace {

using privflock::AnyValue;
using privflock::Count;
using privflock::NonEmpty;
using privflock::Path;
using privflock::Range;

std::string join_key(const std::string& section, const char* key) { return section.empty() ? key : section + "." + key; }

// One key as the schema states it.
struct SchemaKey {
  bool section = false;
  std::string unit;
  std::optional<Range> range;  // numbers
  std::string text;            // other values: how the docs' range column starts
  std::optional<Range> each;   // arrays of bounded numbers: the interval after `text`
};

template <class T>
std::string value_text(const Count& c) {
  if (c.min == c.max && std::is_same_v<T, std::vector<double>>)
    return std::to_string(c.min) + (std::isfinite(c.limit) ? " numbers in " : " finite numbers");
  if (c.min == c.max) return std::to_string(c.min) + " entries";
  if (c.min == 1 && c.max == Count::at_least(1).max) return "non-empty";
  return "at least " + std::to_string(c.min) + " entries";
}

template <class T>
std::string value_text(const AnyValue&) {
  if constexpr (std::is_same_v<T, bool>) {
    return "boolean";
  } else if constexpr (privflock::NamedEnum<T>) {
    std::string s;
    for (const auto& n : enum_names(T{})) s += (s.empty() ? "`" : ", `") + std::string(n.name) + "`";
    return s;
  } else {
    static_assert(std::is_same_v<T, std::uint64_t>);
    return "≥ 0";
  }
}

template <class T>
std::string value_text(const privflock::Interval& in) {
  auto num = [](double x) {
    std::ostringstream os;
    os << x;
    return os.str();
  };
  return "lo ≤ hi in [" + num(in.lo) + ", " + num(in.hi) + "]";
}

template <class T>
std::string value_text(const NonEmpty&) { return "non-empty"; }
template <class T>
std::string value_text(const Path&) { return "path"; }

class SchemaLister {
 public:
  SchemaLister(std::string section, std::map<std::string, SchemaKey>& out) : section_(std::move(section)), out_(out) {}

  template <class T, class Spec>
  void operator()(const char* key, const T&, const Spec& spec, const char* unit, const char*) {
    SchemaKey k;
    k.unit = unit;
    if constexpr (std::is_same_v<Spec, Range>) k.range = spec;
    else k.text = value_text<T>(spec);
    if constexpr (std::is_same_v<Spec, Count>) {
      if (std::isfinite(spec.limit)) k.each = Range::closed(-spec.limit, spec.limit);
    }
    EXPECT_TRUE(out_.emplace(join_key(section_, key), k).second) << "duplicate key " << key;
  }

  template <class S>
  void operator()(const char* key, const S& s, const char*) {
    const std::string path = join_key(section_, key);
    out_[path].section = true;
    SchemaLister sub(path, out_);
    S::visit(s, sub);
  }

 private:
  std::string section_;
  std::map<std::string, SchemaKey>& out_;
};

std::vector<std::string> table_cells(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  for (std::size_t i = 1; i < line.size(); ++i) {
    if (line[i] == '|') {
      const auto b = cell.find_first_not_of(' '), e = cell.find_last_not_of(' ');
      cells.push_back(b == std::string::npos ? "" : cell.substr(b, e - b + 1));
      cell.clear();
    } else {
      cell += line[i];
    }
  }
  return cells;
}

std::string strip_backticks(std::string s) {
  s.erase(std::remove(s.begin(), s.end(), '`'), s.end());
  return s;
}

// "" when the docs' range cell starts with `r` (then ends, or goes on with ", ..." or "; ...").
std::string range_mismatch(const std::string& cell, const Range& r) {
  if (cell.empty() || (cell[0] != '[' && cell[0] != '(')) return "no interval";
  const auto close = cell.find_first_of("])");
  const auto comma = cell.find(", ");
  if (close == std::string::npos || comma == std::string::npos || comma > close) return "no interval";
  const std::string rest = cell.substr(close + 1);
  if (!rest.empty() && rest[0] != ',' && rest[0] != ';') return "text after the interval";
  auto same = [](const std::string& token, const privflock::Bound& b) {
    if (b.sibling) return token == b.sibling;
    char* end = nullptr;
    const double v = std::strtod(token.c_str(), &end);
    return !token.empty() && *end == '\0' && v == b.value;
  };
  if ((cell[0] == '(') != r.lo_open || (cell[close] == ')') != r.hi_open) return "open/closed ends differ";
  if (!same(cell.substr(1, comma - 1), r.lo)) return "lower bound differs";
  if (!same(cell.substr(comma + 2, close - comma - 2), r.hi)) return "upper bound differs";
  return "";
}

void check_doc_row(const std::string& path, const SchemaKey& k, const std::string& unit, const std::string& def,
                   const std::string& range, const json& defaults) {
  SCOPED_TRACE("docs row " + path);
  if (k.section) {
    EXPECT_EQ(def, "") << "a section has no default";
    EXPECT_EQ(range, "") << "a section has no range";
    return;
  }
  if (unit != "-") {
    EXPECT_EQ(unit == "–" ? "" : unit, k.unit) << "unit";
  }
  std::string json_pointer = "/" + path;
  std::replace(json_pointer.begin(), json_pointer.end(), '.', '/');
  json documented;
  try {
    documented = json::parse(strip_backticks(def));
  } catch (const json::exception&) {
    ADD_FAILURE() << "default " << def << " is not a JSON value";
  }
  EXPECT_EQ(documented, defaults.at(json::json_pointer(json_pointer))) << "default";
  if (k.range) {
    EXPECT_EQ(range_mismatch(range, *k.range), "") << "range cell: " << range;
  } else {
    const bool starts = range.compare(0, k.text.size(), k.text) == 0;
    const std::string rest = starts ? range.substr(k.text.size()) : "";
    if (k.each) {
      EXPECT_TRUE(starts) << "range cell: " << range << ", schema: " << k.text;
      EXPECT_EQ(range_mismatch(rest, *k.each), "") << "range cell: " << range;
      return;
    }
    const bool more_names = rest.rfind(", `", 0) == 0;  // an enum value the schema lacks
    EXPECT_TRUE(starts && !more_names && (rest.empty() || rest[0] == ',' || rest[0] == ';'))
        << "range cell: " << range << ", schema: " << k.text;
  }
}

}  // namespace

// Every key in docs/experiment-file.md exists, with the schema's unit, default
// and range, and every key of the schema is documented.
TEST(Config, DocsMatchSchema) {
  std::map<std::string, SchemaKey> schema;
  SchemaLister lister("", schema);
  const Experiment defaults;
  Experiment::visit(defaults, lister);
  const json default_json = privflock::to_json(defaults);

  std::ifstream in(PRIVFLOCK_SOURCE_DIR "/docs/experiment-file.md");
  ASSERT_TRUE(in);
  std::optional<std::string> section;  // the heading's section, "" = top level
  std::set<std::string> documented;
  std::map<std::string, std::size_t> columns;  // of the current table
  std::string line, previous;
  while (std::getline(in, line)) {
    if (line.rfind("#", 0) == 0) {
      const std::string title = line.substr(line.find(' ') + 1);
      section.reset();
      if (title == "Top level") section = "";
      else if (title.size() > 2 && title.front() == '`' && title.back() == '`') section = title.substr(1, title.size() - 2);
      if (section) {
        EXPECT_TRUE(section->empty() || schema.count(*section)) << "heading for no section: " << line;
      }
    } else if (line.rfind("|", 0) == 0 && previous.rfind("|", 0) != 0) {  // a table's header
      ASSERT_TRUE(section) << "a table outside a section's heading, after: " << previous;
      const auto cells = table_cells(line);
      columns.clear();
      for (std::size_t i = 0; i < cells.size(); ++i) columns[cells[i]] = i;
      ASSERT_TRUE(columns.count("key") && columns.count("default") && columns.count("range")) << line;
    } else if (line.rfind("| `", 0) == 0) {
      const auto cells = table_cells(line);
      ASSERT_GT(cells.size(), columns["range"]) << line;
      const std::string path = join_key(*section, strip_backticks(cells[columns["key"]]).c_str());
      const auto it = schema.find(path);
      if (it == schema.end()) {
        ADD_FAILURE() << "the docs describe " << path << ", which the schema does not have";
      } else {
        EXPECT_TRUE(documented.insert(path).second) << path << " documented twice";
        const std::string unit = columns.count("unit") ? cells[columns["unit"]] : "-";
        check_doc_row(path, it->second, unit, cells[columns["default"]], cells[columns["range"]], default_json);
      }
    }
    previous = line;
  }
  for (const auto& [path, k] : schema)
    if (!k.section) {
      EXPECT_TRUE(documented.count(path)) << path << " is not in docs/experiment-file.md";
    }
}

// SBX pairs the population up, so an odd one is rejected with the experiment file.
TEST(Config, SbxNeedsEvenPopulation) {
  EXPECT_NE(error_of(R"({"ga":{"crossover":"sbx","population":9}})")
                .find("ga.population must be even when crossover is \"sbx\", got 9"),
            std::string::npos);
  EXPECT_EQ(error_of(R"({"ga":{"crossover":"sbx","population":8}})"), "");
  EXPECT_EQ(error_of(R"({"ga":{"population":9}})"), "");
}

// A bound named after a sibling key takes its value; the documented ranges of kappa and sample_hz hold.
TEST(Config, RangesWithSiblingBounds) {
  EXPECT_NE(error_of(R"({"flight":{"min_altitude_m":6,"max_altitude_m":3}})")
                .find("flight.max_altitude_m must be in [6, 1000], got 3"),
            std::string::npos);
  const std::string slow = error_of(R"({"flight":{"sample_hz":0.0625}})");
  EXPECT_EQ(slow.rfind("flight.sample_hz must be in [0.1", 0), 0u) << slow;
  EXPECT_NE(slow.find(", 240], got 0.0625"), std::string::npos) << slow;
  EXPECT_NE(error_of(R"({"objective":{"kappa":2e9}})").find("objective.kappa must be in [-1000000000, 1000000000]"),
            std::string::npos);
  EXPECT_EQ(error_of(R"({"objective":{"kappa":-1e9}})"), "");
  EXPECT_NE(error_of(R"({"pretrain":{"trajectories":[]}})").find("pretrain.trajectories must have at least 1 entry"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"name":""})").find("name must be a non-empty string"), std::string::npos);
}

// Enum names have one table each; to_string and from_string are inverses.
TEST(Config, EnumNamesRoundTrip) {
  using namespace privflock;
  for (const auto& n : kTrajectoryNames) EXPECT_EQ(from_string<TrajectoryKind>(to_string(n.value), "x"), n.value);
  for (const auto& n : kSelectionNames) EXPECT_EQ(from_string<Selection>(to_string(n.value), "x"), n.value);
  for (const auto& n : kCrossoverNames) EXPECT_EQ(from_string<Crossover>(to_string(n.value), "x"), n.value);
  for (const auto& n : kMutationNames) EXPECT_EQ(from_string<Mutation>(to_string(n.value), "x"), n.value);
  EXPECT_STREQ(to_string(Crossover::single_point), "single");
  try {
    from_string<Mutation>("gauss", "ga.mutation");
    ADD_FAILURE() << "no throw";
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "ga.mutation must be one of \"uniform\", \"polynomial\", got \"gauss\"");
  }
}

// A complete `ga` object (a GA checkpoint's config) reads back; a missing key is named.
TEST(Config, GaConfigJsonNeedsEveryKey) {
  privflock::GaConfig g;
  g.population = 12;
  g.crossover = privflock::Crossover::sbx;
  g.eta_m = 7.5;
  const json j = privflock::to_json(g);
  EXPECT_EQ(j.size(), 11u);
  EXPECT_EQ(privflock::to_json(privflock::ga_config_from_json(j, "config")), j);
  json partial = j;
  partial.erase("eta_m");
  try {
    privflock::ga_config_from_json(partial, "config");
    ADD_FAILURE() << "no throw";
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "config.eta_m is missing");
  }
  partial = j;
  partial["extra"] = 1;
  EXPECT_THROW(privflock::ga_config_from_json(partial, "config"), ConfigError);
}
