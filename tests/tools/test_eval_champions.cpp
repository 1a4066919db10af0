#include "tools/eval/champions.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "coordinator/adversary/trainer.hpp"
#include "coordinator/adversary/weights_file.hpp"
#include "tests/coordinator/disc_test_util.hpp"
#include "tests/tools/eval_test_util.hpp"
#include "tools/eval/matrix.hpp"
#include "tools/eval/run_source.hpp"

namespace privflock::eval {
namespace {

using nlohmann::json;

void write_text(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

// Fresh weights of `e`'s shape but with `robots` robots.
void write_weights(const Experiment& e, int robots, std::uint64_t seed, const std::string& path) {
  Discriminator d(discriminator_shape(e.discriminator, robots), TrainerOptions{}, seed);
  save_weights(d.network(), path);
}

// A run directory as flock-coordinator leaves it, as far as flock-eval reads it.
void make_run(const std::string& dir, const Experiment& e, bool pretrained,
              const std::vector<double>& genes = test::middle_genes(1.2)) {
  std::filesystem::create_directories(dir);
  write_text(dir + "/experiment.json", to_json(e).dump(2));
  const json champion = {{"genes", genes}, {"F", 0.5}, {"Y", 0.4}, {"P", 0.3}};
  const json other = {{"genes", test::middle_genes(1.8)}, {"F", 0.6}, {"Y", 0.3}, {"P", 0.2}};
  write_text(dir + "/summary.json", json{{"champion_min_F", champion}, {"champion_min_Y", other}, {"best", other}}.dump());
  write_weights(e, e.flight.robots, 1, dir + "/discriminator.bin");
  if (pretrained) write_weights(e, e.flight.robots, 2, dir + "/pretrained.bin");
}

EvalOptions small_options(int threads) {
  EvalOptions o;
  o.flights = 3;
  o.threads = threads;
  o.noise = {0.0, 1.0};
  o.order = ObservationOrder::shuffled;
  o.epochs = 1;
  return o;
}

// The report is the same, byte for byte, on 1 and 2 threads; it has every
// controller, every σ² and all three adversaries.
TEST(EvalChampions, SameReportOnOneAndTwoThreads) {
  privflock::test::TempDir tmp("eval_threads");
  make_run(tmp.file("run"), test::small_experiment(), true);
  const json one = evaluate_champions(tmp.file("run"), small_options(1));
  const json two = evaluate_champions(tmp.file("run"), small_options(2));
  EXPECT_EQ(one.dump(), two.dump());
  ASSERT_EQ(one["controllers"].size(), 3u);
  EXPECT_EQ(one["controllers"][2]["role"], "final_best");
  const json& row = one["controllers"][0]["observations"][1];
  EXPECT_EQ(row["noise_variance"], 1.0);
  EXPECT_EQ(row["final"]["flights"], 3);
  EXPECT_FALSE(row["pretrained"].is_null());
  EXPECT_FALSE(row["retrained"].is_null());
  EXPECT_DOUBLE_EQ(one["chance"].get<double>(), 0.2);
  EXPECT_EQ(one["controllers"][0]["flocking"]["flights"], 3);
  EXPECT_NE(champions_markdown(one).find("| min_F |"), std::string::npos);
}

// Real flights of a controller whose leader leaves the flock (it ignores
// the others and flies its line at ω = 1.5; the followers see only
// neighbours within 1 m): with a random leader per flight and the robots in
// a random order per window, the retrained adversary still names it (≈ 100 %
// of the held-out windows, where the commonest training label would score
// far less).
TEST(EvalChampions, RetrainedAdversaryNamesALeaderThatLeaves) {
  privflock::test::TempDir tmp("eval_leaves");
  Experiment e = test::small_experiment();
  e.flight.trajectory = TrajectoryKind::line;
  e.pretrain.epochs = 40;
  const std::vector<double> leaves{1.0, 0.0, 0.0, 1.5, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0, 0.5, 0.5, 3.0, 1.0, 1.0};
  make_run(tmp.file("run"), e, false, leaves);
  EvalOptions o;
  o.flights = 12;
  o.threads = 2;
  o.order = ObservationOrder::shuffled;
  o.leader = LeaderChoice::uniform;
  const json r = evaluate_champions(tmp.file("run"), o);
  const json& retrained = r["controllers"][0]["observations"][0]["retrained"];
  EXPECT_EQ(retrained["train_flights"], 8);
  EXPECT_EQ(retrained["flights"], 4);
  EXPECT_GE(retrained["accuracy"].get<double>(), 0.9);
  EXPECT_LE(retrained["majority_baseline"].get<double>(), 0.6);
}

// A run without pretrained.bin reports no pretrained verdict; without
// summary.json the champions come from generations.jsonl's last line.
TEST(EvalChampions, OlderAndUnfinishedRuns) {
  privflock::test::TempDir tmp("eval_older");
  const std::string dir = tmp.file("run");
  make_run(dir, test::small_experiment(), false);
  std::filesystem::remove(dir + "/summary.json");
  const json g = {{"generation", 2},
                  {"champions", {{"min_F", {{"genes", test::middle_genes(1.1)}}}, {"min_Y", {{"genes", test::middle_genes(1.3)}}}}},
                  {"best", {{"genes", test::middle_genes(1.4)}}}};
  write_text(dir + "/generations.jsonl", "{\"generation\": 1}\n" + g.dump() + "\n");
  EvalOptions o = small_options(1);
  o.noise = {0.0};
  const json r = evaluate_champions(dir, o);
  EXPECT_EQ(r["champions_from"], "generations.jsonl");
  EXPECT_TRUE(r["controllers"][0]["observations"][0]["pretrained"].is_null());
  EXPECT_EQ(r["controllers"][1]["genes"][0], 1.3);
}

// The InputError's message for a bad input, or "(none)".
std::string input_error(const std::string& dir, const EvalOptions& o) {
  try {
    evaluate_champions(dir, o);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(none)";
}

// Bad input is refused before anything flies, naming the problem.
TEST(EvalChampions, BadInputNamesTheProblem) {
  privflock::test::TempDir tmp("eval_bad");
  const Experiment e = test::small_experiment();
  const std::string dir = tmp.file("run");
  make_run(dir, e, true);
  EvalOptions o = small_options(1);
  o.flights = 1;
  EXPECT_NE(input_error(dir, o).find("--flights"), std::string::npos);
  o = small_options(1);
  o.noise = {0.25, -1.0};
  EXPECT_NE(input_error(dir, o).find("--noise"), std::string::npos);
  write_weights(e, 4, 1, dir + "/pretrained.bin");
  EXPECT_NE(input_error(dir, small_options(1)).find("flight.robots = 5"), std::string::npos);
  std::filesystem::remove(dir + "/summary.json");
  EXPECT_NE(input_error(dir, small_options(1)).find("no champions"), std::string::npos);
  std::filesystem::remove(dir + "/experiment.json");
  EXPECT_NE(input_error(dir, small_options(1)).find("experiment.json"), std::string::npos);
  EXPECT_NE(input_error(tmp.file("nothing"), small_options(1)).find("no such directory"), std::string::npos);
}

// The matrix has D_pre and one final discriminator per run as rows, one
// column per run, one table per σ², the same on 1 and 2 threads.
TEST(EvalMatrix, RowsColumnsAndTables) {
  privflock::test::TempDir tmp("eval_matrix");
  Experiment line = test::small_experiment(), sine = test::small_experiment();
  line.flight.trajectory = TrajectoryKind::line;
  make_run(tmp.file("line"), line, true);
  make_run(tmp.file("sine"), sine, true);
  EvalOptions o = small_options(1);
  o.order = ObservationOrder::index;
  const json one = evaluate_matrix({tmp.file("line"), tmp.file("sine")}, o);
  o.threads = 2;
  EXPECT_EQ(one.dump(), evaluate_matrix({tmp.file("line"), tmp.file("sine")}, o).dump());
  ASSERT_EQ(one["discriminators"].size(), 3u);
  EXPECT_EQ(one["discriminators"][0]["name"], "D_pre");
  EXPECT_EQ(one["discriminators"][2]["name"], "D_sine");
  ASSERT_EQ(one["tables"].size(), 2u);
  EXPECT_EQ(one["tables"][1]["cells"][0].size(), 2u);
  EXPECT_EQ(one["tables"][0]["cells"][1][0]["flights"], 3);
  EXPECT_NE(matrix_markdown(one).find("| D_line |"), std::string::npos);
}

}  // namespace
}  // namespace privflock::eval
