// The run's records of the adversary's held-out accuracy: the tally over a
// generation's flights, and the keys a run on tests/data/tiny.json writes to
// generations.jsonl and summary.json, recomputed from flights.jsonl.
#include "coordinator/run/run_records.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <numeric>
#include <sstream>

#include <unistd.h>

#include <gtest/gtest.h>

#include "common/atomic_file.hpp"
#include "coordinator/cluster/local_evaluator.hpp"
#include "coordinator/run/run_loop.hpp"

namespace fs = std::filesystem;

namespace privflock {
namespace {

using json = nlohmann::json;

ScoredFlight judged(bool ok, double accuracy, int windows) {
  ScoredFlight s;
  s.ok = ok;
  s.adversary.accuracy = accuracy;
  s.adversary.windows = windows;
  return s;
}

std::vector<json> lines(const std::string& path) {
  std::vector<json> out;
  std::istringstream in(read_file(path));
  for (std::string l; std::getline(in, l);) out.push_back(json::parse(l));
  return out;
}

// One run of tiny.json shared by the tests below (a directory per process: ctest runs them in parallel).
class RunRecordsRun : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    experiment_ = load_experiment(PRIVFLOCK_SOURCE_DIR "/tests/data/tiny.json");
    dir_ = (fs::temp_directory_path() / ("privflock_runrecords_" + std::to_string(::getpid()))).string();
    fs::remove_all(dir_);
    RunDirectory rd(dir_, nullptr);
    LocalEvaluator ev(2);
    ProgressDisplay display(false);
    RunLoop loop(experiment_, rd, ev, display);
    loop.add_status_listener([](const RunStatus& st) {
      if (st.snapshot.phase == RunPhase::pretrain) pretrain_held_out_ = st.snapshot.held_out_accuracy;
      final_held_out_ = st.snapshot.held_out_accuracy;
    });
    loop.run();
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static std::vector<json> generations() { return lines(dir_ + "/generations.jsonl"); }

  // Per generation, the ok flights' adversary verdicts from flights.jsonl: Σ accuracy·windows, Σ windows, flights.
  struct Recomputed {
    double correct = 0;
    std::int64_t windows = 0, flights = 0;
  };
  static std::map<int, Recomputed> recomputed() {
    std::map<int, Recomputed> by_generation;
    for (const json& f : lines(dir_ + "/flights.jsonl")) {
      if (f["phase"] == "pretrain" || !f.contains("adversary")) continue;
      const json& a = f["adversary"];
      const int w = a["windows"].get<int>();
      Recomputed& r = by_generation[f["generation"].get<int>()];
      r.correct += a["accuracy"].get<double>() * w;
      r.windows += w;
      r.flights += w > 0;
    }
    return by_generation;
  }

  static inline Experiment experiment_;
  static inline std::string dir_;
  static inline double pretrain_held_out_ = 0, final_held_out_ = 0;  // the status' held-out accuracy
};

// The tally counts only ok flights with windows, recovers correct windows from accuracy, and adds up.
TEST(RunRecords, HeldOutTallyCountsOkFlightsWindowWeighted) {
  const std::vector<ScoredFlight> scores{judged(true, 1.0 / 3.0, 21), judged(false, 1.0, 21),
                                         judged(true, 0.0, 0), judged(true, 0.5, 4)};
  const HeldOutTally t = held_out_tally(scores);
  EXPECT_EQ(t.correct, 7 + 2);
  EXPECT_EQ(t.windows, 25);
  EXPECT_EQ(t.flights, 2);
  EXPECT_DOUBLE_EQ(t.accuracy(), 9.0 / 25.0);
  EXPECT_TRUE(std::isnan(HeldOutTally{}.accuracy()));
  HeldOutTally sum = t;
  sum += held_out_tally(std::vector<ScoredFlight>{judged(true, 1.0, 5)});
  EXPECT_EQ(sum.correct, 14);
  EXPECT_EQ(sum.windows, 30);
  EXPECT_EQ(sum.flights, 3);
}

// Every generation line's "discriminator" keeps its training keys and adds the held-out ones, chance 1/N.
TEST_F(RunRecordsRun, GenerationLinesCarryHeldOutKeys) {
  const auto gens = generations();
  ASSERT_EQ(gens.size(), 9u);
  for (const json& g : gens) {
    const json& d = g["discriminator"];
    for (const char* k : {"loss", "accuracy", "windows", "archived_flights", "held_out_accuracy", "held_out_windows",
                          "held_out_flights", "chance", "archive_labels", "majority_share"})
      EXPECT_TRUE(d.contains(k)) << "generation " << g["generation"] << " lacks " << k;
    EXPECT_DOUBLE_EQ(d["chance"].get<double>(), 1.0 / experiment_.flight.robots);
  }
}

// held_out_accuracy is Σ correct windows / Σ windows over the generation's ok flights in flights.jsonl.
TEST_F(RunRecordsRun, HeldOutAccuracyIsTheFlightsWindowWeightedMean) {
  const auto by_generation = recomputed();
  bool some_differ_from_training = false;
  for (const json& g : generations()) {
    const json& d = g["discriminator"];
    const Recomputed& r = by_generation.at(g["generation"].get<int>());
    ASSERT_GT(r.windows, 0);
    EXPECT_EQ(d["held_out_windows"].get<std::int64_t>(), r.windows);
    EXPECT_EQ(d["held_out_flights"].get<std::int64_t>(), r.flights);
    EXPECT_NEAR(d["held_out_accuracy"].get<double>(), r.correct / static_cast<double>(r.windows), 1e-12)
        << "generation " << g["generation"];
    some_differ_from_training |= d["held_out_accuracy"] != d["accuracy"];
  }
  EXPECT_TRUE(some_differ_from_training);  // not the training accuracy under another name
}

// archive_labels has N entries adding up to the archive's windows; majority_share is largest / total.
TEST_F(RunRecordsRun, ArchiveLabelHistogramMatchesTheArchive) {
  for (const json& g : generations()) {
    const json& d = g["discriminator"];
    const auto labels = d["archive_labels"].get<std::vector<int>>();
    ASSERT_EQ(labels.size(), static_cast<std::size_t>(experiment_.flight.robots));
    const int total = std::accumulate(labels.begin(), labels.end(), 0);
    EXPECT_EQ(total, d["windows"].get<int>()) << "generation " << g["generation"];
    ASSERT_GT(total, 0);
    EXPECT_DOUBLE_EQ(d["majority_share"].get<double>(),
                     *std::max_element(labels.begin(), labels.end()) / static_cast<double>(total));
  }
}

// summary.json keeps loss and accuracy and names the last and the mean (generations 1..G, pooled) held-out accuracy.
TEST_F(RunRecordsRun, SummaryNamesHeldOutAccuracy) {
  const json s = json::parse(read_file(dir_ + "/summary.json"));
  const json& d = s["discriminator"];
  const auto gens = generations();
  EXPECT_TRUE(d.contains("loss"));
  EXPECT_EQ(d["accuracy"], gens.back()["discriminator"]["accuracy"]);
  EXPECT_EQ(d["held_out_accuracy"], gens.back()["discriminator"]["held_out_accuracy"]);
  double correct = 0;
  std::int64_t windows = 0;
  for (const auto& [g, r] : recomputed())
    if (g >= 1) {
      correct += r.correct;
      windows += r.windows;
    }
  EXPECT_NEAR(d["held_out_accuracy_mean"].get<double>(), correct / static_cast<double>(windows), 1e-12);
  EXPECT_DOUBLE_EQ(d["chance"].get<double>(), 1.0 / experiment_.flight.robots);
}

// The run's status carries the last generation's held-out accuracy, and none before generation 0 is judged.
TEST_F(RunRecordsRun, StatusCarriesTheLastHeldOutAccuracy) {
  EXPECT_TRUE(std::isnan(pretrain_held_out_));
  EXPECT_EQ(final_held_out_, generations().back()["discriminator"]["held_out_accuracy"].get<double>());
}

}  // namespace
}  // namespace privflock
