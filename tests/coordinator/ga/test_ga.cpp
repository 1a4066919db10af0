// Tests for coordinator/ga/ga.*: config checks, μ+λ reinsertion, ask/tell
// order, determinism and checkpoints. The operators' own tests are in
// test_genetic_operators.cpp; the distributional comparison with pagmo itself
// is in test_ga_pagmo.cpp.
#include "coordinator/ga/ga.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/coordinator/ga/ga_test_support.hpp"

namespace privflock {
namespace {

using namespace ga_testing;

// Defaults are the reference project's sga call (population 10, truncated 3, single, cr 0.9, uniform, m 0.02).
TEST(GaConfigDefaults, MatchReferenceSgaCall) {
  const GaConfig c;
  EXPECT_EQ(c.population, 10);
  EXPECT_EQ(c.selection, Selection::truncated);
  EXPECT_EQ(c.selection_param, 3);
  EXPECT_EQ(c.crossover, Crossover::single_point);
  EXPECT_DOUBLE_EQ(c.crossover_probability, 0.9);
  EXPECT_DOUBLE_EQ(c.eta_c, 1.0);
  EXPECT_EQ(c.mutation, Mutation::uniform);
  EXPECT_DOUBLE_EQ(c.mutation_probability, 0.02);
  EXPECT_DOUBLE_EQ(c.eta_m, 1.0);
}

// Invalid settings are rejected with the key and the bad value in the message.
TEST(GeneticAlgorithm, RejectsInvalidConfigAndBounds) {
  auto msg = [](GaConfig c) {
    try {
      GeneticAlgorithm ga(c, gene_lower(), gene_upper(), 1);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no throw");
  };
  GaConfig c;
  c.crossover_probability = 1.3;
  EXPECT_NE(msg(c).find("ga.crossover_probability"), std::string::npos);
  EXPECT_NE(msg(c).find("1.3"), std::string::npos);
  c = {};
  c.selection_param = 11;
  EXPECT_NE(msg(c).find("ga.selection_param"), std::string::npos);
  c = {};
  c.population = 1;
  EXPECT_NE(msg(c).find("ga.population"), std::string::npos);
  c = {};
  c.crossover = Crossover::sbx;
  c.population = 9;
  c.selection_param = 3;
  EXPECT_NE(msg(c).find("even"), std::string::npos);
  c = {};
  c.eta_m = 0.5;
  EXPECT_NE(msg(c).find("ga.eta_m"), std::string::npos);
  EXPECT_THROW(GeneticAlgorithm(GaConfig{}, {0.0, 1.0}, {1.0}, 1), std::invalid_argument);
  EXPECT_THROW(GeneticAlgorithm(GaConfig{}, {2.0}, {1.0}, 1), std::invalid_argument);
}

// μ+λ: survivors are the best M of parents + offspring, sorted, ties to offspring first, NaN worst.
TEST(GeneticAlgorithm, ReinsertKeepsBestOfParentsAndOffspring) {
  GaConfig cfg;
  cfg.population = 4;
  cfg.selection_param = 2;
  const std::vector<double> lo(2, 0.0), hi(2, 1.0);
  GeneticAlgorithm ga(cfg, lo, hi, 1);
  ga.set_population({{0.1, 0.1}, {0.2, 0.2}, {0.3, 0.3}, {0.4, 0.4}}, {4.0, kNaN, 2.0, 1.0});
  EXPECT_EQ(ga.ids(), (std::vector<std::uint64_t>{0, 1, 2, 3}));
  EXPECT_EQ(ga.best_index(), 3u);
  const auto kids = ga.make_offspring();
  ASSERT_EQ(kids.size(), 4u);
  EXPECT_EQ(ga.offspring_ids(), (std::vector<std::uint64_t>{4, 5, 6, 7}));
  ga.reinsert(std::vector<double>{3.0, 2.0, kInf, 0.5});
  EXPECT_EQ(ga.scores(), (std::vector<double>{0.5, 1.0, 2.0, 2.0}));
  // The offspring with score 2 (pool index 1) precedes the parent with score 2.
  EXPECT_EQ(ga.ids(), (std::vector<std::uint64_t>{7, 3, 5, 2}));
  EXPECT_EQ(ga.population()[0], kids[3]);
  EXPECT_EQ(ga.population()[1], (Chromosome{0.4, 0.4}));
  EXPECT_EQ(ga.population()[2], kids[1]);
  EXPECT_EQ(ga.population()[3], (Chromosome{0.3, 0.3}));
  EXPECT_EQ(ga.generation(), 1);
  EXPECT_FALSE(ga.has_pending_offspring());
  // Best score never gets worse over generations.
  GeneticAlgorithm g2 = started(GaConfig{}, 21);
  double best = g2.best_score();
  for (int i = 0; i < 30; ++i) {
    run_generations(g2, 1);
    EXPECT_LE(g2.best_score(), best);
    best = g2.best_score();
    EXPECT_TRUE(std::is_sorted(g2.scores().begin(), g2.scores().end()));
  }
}

// Calls out of order are errors, not silent state corruption.
TEST(GeneticAlgorithm, AskTellOrderIsEnforced) {
  GeneticAlgorithm ga(GaConfig{}, gene_lower(), gene_upper(), 1);
  EXPECT_THROW(ga.make_offspring(), std::logic_error);
  EXPECT_THROW(ga.reinsert(std::vector<double>(10, 0.0)), std::logic_error);
  EXPECT_THROW(ga.set_scores(std::vector<double>(10, 0.0)), std::logic_error);
  auto x = ga.random_population();
  auto bad = x;
  bad[3][5] = 99.0;
  EXPECT_THROW(ga.set_population(bad, std::vector<double>(10, 0.0)), std::invalid_argument);
  EXPECT_THROW(ga.set_population(x, std::vector<double>(9, 0.0)), std::invalid_argument);
  ga.set_population(x, std::vector<double>(10, 0.0));
  ga.make_offspring();
  EXPECT_THROW(ga.make_offspring(), std::logic_error);
  EXPECT_THROW(ga.reinsert(std::vector<double>(9, 0.0)), std::invalid_argument);
  ga.set_scores(std::vector<double>(10, 1.0));  // rescoring parents is allowed any time
  ga.reinsert(std::vector<double>(10, 0.0));
  EXPECT_EQ(ga.generation(), 1);
}

// Same seed → identical populations, scores and ids; another seed → different ones.
TEST(GeneticAlgorithm, SameSeedSameRun) {
  for (const GaConfig& cfg : all_operator_combinations()) {
    GeneticAlgorithm a = started(cfg, 42), b = started(cfg, 42), c = started(cfg, 43);
    for (int gen = 0; gen < 25; ++gen) {
      run_generations(a, 1);
      run_generations(b, 1);
      run_generations(c, 1);
      ASSERT_EQ(a.population(), b.population());
      ASSERT_EQ(a.scores(), b.scores());
      ASSERT_EQ(a.ids(), b.ids());
    }
    EXPECT_NE(a.population(), c.population());
    EXPECT_EQ(a.to_json().dump(), b.to_json().dump());
  }
}

// Save → load → continue equals not stopping, bit for bit, at a generation boundary and mid-generation.
TEST(GeneticAlgorithm, CheckpointRoundTripContinuesIdentically) {
  for (const GaConfig& cfg : all_operator_combinations()) {
    GeneticAlgorithm straight = started(cfg, 77);
    GeneticAlgorithm stopped = started(cfg, 77);
    run_generations(straight, 10);
    run_generations(stopped, 10);
    // Generation boundary: through text, as a checkpoint file would be.
    GeneticAlgorithm resumed = GeneticAlgorithm::from_json(nlohmann::json::parse(stopped.to_json().dump()));
    EXPECT_EQ(resumed.to_json(), stopped.to_json());
    EXPECT_TRUE(resumed.rng() == stopped.rng());
    // Mid-generation: offspring made, not yet scored.
    auto kids_straight = straight.make_offspring();
    auto kids_resumed = resumed.make_offspring();
    ASSERT_EQ(kids_straight, kids_resumed);
    GeneticAlgorithm resumed2 = GeneticAlgorithm::from_json(nlohmann::json::parse(resumed.to_json().dump()));
    ASSERT_TRUE(resumed2.has_pending_offspring());
    EXPECT_EQ(resumed2.offspring(), kids_straight);
    auto f = evaluate(kids_straight, straight);
    f[0] = kNaN;  // a failed flight survives the checkpoint as NaN
    f[1] = kInf;
    straight.reinsert(f);
    resumed2.reinsert(f);
    run_generations(straight, 10);
    run_generations(resumed2, 10);
    ASSERT_EQ(straight.population(), resumed2.population());
    ASSERT_EQ(straight.ids(), resumed2.ids());
    ASSERT_EQ(straight.to_json().dump(), resumed2.to_json().dump());
  }
}

// A checkpoint before set_population round-trips and still draws the same initial population.
TEST(GeneticAlgorithm, CheckpointWithoutPopulationRoundTrips) {
  GeneticAlgorithm a(GaConfig{}, gene_lower(), gene_upper(), 5);
  GeneticAlgorithm b = GeneticAlgorithm::from_json(nlohmann::json::parse(a.to_json().dump()));
  EXPECT_FALSE(b.has_population());
  EXPECT_EQ(a.random_population(), b.random_population());
}

// Malformed checkpoints are rejected, naming the offending key.
TEST(GeneticAlgorithm, FromJsonRejectsMalformedCheckpoints) {
  const nlohmann::json good = started(GaConfig{}, 1).to_json();
  auto expect_error = [](nlohmann::json j, const std::string& key) {
    try {
      GeneticAlgorithm::from_json(j);
      ADD_FAILURE() << "no throw for " << key;
    } catch (const std::exception& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  };
  auto j = good;
  j.erase("rng");
  expect_error(j, "rng");
  j = good;
  j["format"] = "other";
  expect_error(j, "format");
  j = good;
  j["population"][2][0] = 100.0;
  expect_error(j, "gene 0");
  j = good;
  j["config"]["selection"] = "roulette";
  expect_error(j, "config.selection");
  j = good;
  j["config"]["mutation_probability"] = 2.0;
  expect_error(j, "ga.mutation_probability");
  j = good;
  j["rng"]["words"][1] = "0x12";
  expect_error(j, "rng.words");
  j = good;
  j["scores"][0] = "bad";
  expect_error(j, "scores");
}

// A "privflock.ga/1" checkpoint as the format has always been written (SBX,
// polynomial mutation, tournament; parents scored NaN, -inf and +inf; offspring
// pending) loads unchanged and continues exactly as the GA that wrote it did.
const char* const kCheckpointV1 =
    R"({"config":{"crossover":"sbx","crossover_probability":0.9,"eta_c":1.0,"eta_m":1.0,"generations":20,"mutat)"
    R"(ion":"polynomial","mutation_probability":0.3,"population":6,"rescore_parents":false,"selection":"tournam)"
    R"(ent","selection_param":2},"format":"privflock.ga/1","generation":3,"ids":[23,18,17,20,14,22],"lower":[1.)"
    R"(0,-1.0,-1.0,0.5],"next_id":30,"offspring":[[1.6192242286309062,-0.8059948405616756,-0.6074185875536365,0)"
    R"(.6993461975530979],[1.2278956655379423,-0.5861620105202092,-0.9541040059424583,0.8271362925550132],[1.26)"
    R"(99600857437146,-0.8191196419552644,0.25357312699629575,0.7000802644657376],[1.1563913342391383,-0.586162)"
    R"(0105202092,0.9668168460788842,0.8264022256423736],[1.7055326898749166,-0.8191196419552644,-0.78883809635)"
    R"(38937,0.5872107662557078],[1.487417825470947,0.025154432686192663,-0.5852985283766956,0.7000802644657376)"
    R"(]],"offspring_ids":[24,25,26,27,28,29],"population":[[1.2699600857437146,-0.8191196419552644,-0.46035651)"
    R"(57061309,0.7000802644657376],[1.2129722337072064,-0.5974525173057275,-0.5991409255799071,0.7866833558060)"
    R"(189],[1.6192242286309062,-0.8191196419552644,-0.9137801090244584,0.7000802644657376],[1.6192242286309062)"
    R"(,-0.8059948405616756,-0.9137801090244584,0.7000802644657376],[1.2278956655379423,-0.5861620105202092,-0.)"
    R"(6106729535574389,0.8264022256423736],[1.7097157861319656,-0.9428580738291449,-0.918635773167974,0.700080)"
    R"(2644657376]],"rng":{"has_spare":false,"spare_bits":"0x0000000000000000","words":["0x445882f89943cfa7","0)"
    R"(x3adad2c1c7e66cc3","0x76d7d68024ad6f94","0x857a2739837960a2"]},"scores":[0.4368433541906523,"nan",0.4636)"
    R"(2233107844625,0.4685426290407442,"-inf","inf"],"upper":[2.0,1.0,1.0,1.5]})";
const char* const kCheckpointV1After3Generations =
    R"({"config":{"crossover":"sbx","crossover_probability":0.9,"eta_c":1.0,"eta_m":1.0,"generations":20,"mutat)"
    R"(ion":"polynomial","mutation_probability":0.3,"population":6,"rescore_parents":false,"selection":"tournam)"
    R"(ent","selection_param":2},"format":"privflock.ga/1","generation":6,"ids":[14,24,25,26,28,31],"lower":[1.)"
    R"(0,-1.0,-1.0,0.5],"next_id":42,"offspring":[],"offspring_ids":[],"population":[[1.2278956655379423,-0.586)"
    R"(1620105202092,-0.6106729535574389,0.8264022256423736],[1.6192242286309062,-0.8059948405616756,-0.6074185)"
    R"(875536365,0.6993461975530979],[1.2278956655379423,-0.5861620105202092,-0.9541040059424583,0.827136292555)"
    R"(0132],[1.2699600857437146,-0.8191196419552644,0.25357312699629575,0.7000802644657376],[1.705532689874916)"
    R"(6,-0.8191196419552644,-0.7888380963538937,0.5872107662557078],[1.2436068133387668,-0.8400976143995325,-0)"
    R"(.6108377048937641,0.6855736511422732]],"rng":{"has_spare":false,"spare_bits":"0x0000000000000000","words)"
    R"(":["0x497ff46a85b3f3ba","0x57b19db5a54a4a8f","0x7641d0faf229f3fe","0x44858538f8de14b7"]},"scores":["-inf)"
    R"(",0.0,0.1,0.2,0.4,0.4035091989392343],"upper":[2.0,1.0,1.0,1.5]})";

TEST(GeneticAlgorithm, CheckpointFormatIsStable) {
  GeneticAlgorithm ga = GeneticAlgorithm::from_json(nlohmann::json::parse(kCheckpointV1));
  EXPECT_EQ(ga.to_json().dump(), kCheckpointV1);
  ASSERT_TRUE(ga.has_pending_offspring());
  EXPECT_TRUE(std::isnan(ga.scores()[1]));
  EXPECT_EQ(ga.scores()[4], -kInf);
  EXPECT_EQ(ga.scores()[5], kInf);
  std::vector<double> f(6);
  for (std::size_t i = 0; i < f.size(); ++i) f[i] = i == 3 ? kInf : 0.1 * static_cast<double>(i);
  ga.reinsert(f);
  for (int gen = 0; gen < 2; ++gen) {
    const auto kids = ga.make_offspring();
    std::vector<double> s;
    for (const auto& k : kids) s.push_back(k[0] + k[1]);
    ga.reinsert(s);
  }
  EXPECT_EQ(ga.to_json().dump(), kCheckpointV1After3Generations);
}

// The GA optimises: 50 generations on a sphere over the gene box get far below random search's start.
TEST(GeneticAlgorithm, ImprovesOnSphere) {
  GeneticAlgorithm ga = started(GaConfig{}, 3);
  const double start = ga.best_score();
  run_generations(ga, 50);
  EXPECT_LT(ga.best_score(), 0.5 * start);
  EXPECT_TRUE(ga.done());
}

}  // namespace
}  // namespace privflock
