// Distributional comparison of privflock's GA with pagmo 2's `sga` (the GA the
// paper used). The random streams differ (our Rng vs pagmo's mt19937), so runs
// cannot match bit for bit; instead, for each operator setting, 30 seeded runs
// of each on 16-D Rastrigin and Rosenbrock (pagmo's problems and bounds,
// population 10, 50 generations) must give final-best distributions that a
// two-sided Mann-Whitney U test cannot tell apart at alpha = 0.01, with medians
// within a factor of 1.5 of each other. Test-only dependency on pagmo.
#include "coordinator/ga/ga.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <pagmo/algorithm.hpp>
#include <pagmo/algorithms/sga.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>
#include <pagmo/problems/rastrigin.hpp>
#include <pagmo/problems/rosenbrock.hpp>

namespace privflock {
namespace {

constexpr int kDim = 16;
constexpr int kPopulation = 10;
constexpr int kGenerations = 50;
constexpr int kSeeds = 30;
constexpr double kAlpha = 0.01;
constexpr double kMedianFactor = 1.5;

struct Setting {
  std::string name;
  GaConfig ga;
};

const char* pagmo_name(Selection s) { return s == Selection::truncated ? "truncated" : "tournament"; }
const char* pagmo_name(Crossover c) { return c == Crossover::single_point ? "single" : "sbx"; }
const char* pagmo_name(Mutation m) { return m == Mutation::uniform ? "uniform" : "polynomial"; }

std::vector<Setting> settings() {
  std::vector<Setting> out;
  GaConfig ref;  // the reference project's call: truncated 3, single, cr 0.9, uniform, m 0.02
  ref.population = kPopulation;
  ref.generations = kGenerations;
  out.push_back({"reference", ref});
  GaConfig t = ref;
  t.selection = Selection::tournament;
  t.selection_param = 2;
  t.crossover = Crossover::sbx;
  t.eta_c = 10.0;
  t.mutation = Mutation::polynomial;
  t.mutation_probability = 0.1;
  t.eta_m = 10.0;
  out.push_back({"tournament2-sbx-polynomial", t});
  GaConfig u = ref;
  u.crossover = Crossover::sbx;
  u.mutation_probability = 0.1;
  out.push_back({"truncated3-sbx-uniform", u});
  GaConfig v = ref;
  v.selection = Selection::tournament;
  v.selection_param = 3;
  v.mutation = Mutation::polynomial;
  v.mutation_probability = 0.1;
  v.eta_m = 5.0;
  out.push_back({"tournament3-single-polynomial", v});
  return out;
}

double ours_final_best(const pagmo::problem& prob, const GaConfig& cfg, unsigned seed) {
  const auto [lo, hi] = prob.get_bounds();
  GeneticAlgorithm ga(cfg, lo, hi, seed);
  auto evaluate = [&](const std::vector<Chromosome>& x) {
    std::vector<double> f;
    for (const auto& c : x) f.push_back(prob.fitness(c)[0]);
    return f;
  };
  auto x = ga.random_population();
  auto f = evaluate(x);
  ga.set_population(std::move(x), std::move(f));
  while (!ga.done()) {
    auto kids = ga.make_offspring();
    ga.reinsert(evaluate(kids));
  }
  return ga.best_score();
}

double pagmo_final_best(const pagmo::problem& prob, const GaConfig& cfg, unsigned seed) {
  pagmo::population pop(prob, static_cast<pagmo::population::size_type>(cfg.population), seed);
  // sga(gen, cr, eta_c, m, param_m, param_s, crossover, mutation, selection, seed)
  pagmo::algorithm algo(pagmo::sga(static_cast<unsigned>(cfg.generations), cfg.crossover_probability, cfg.eta_c,
                                   cfg.mutation_probability, cfg.eta_m, static_cast<unsigned>(cfg.selection_param),
                                   pagmo_name(cfg.crossover), pagmo_name(cfg.mutation), pagmo_name(cfg.selection),
                                   seed));
  pop = algo.evolve(pop);
  return pop.champion_f()[0];
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// Two-sided Mann-Whitney U test, normal approximation with tie correction
// (adequate for 30 + 30 samples). Returns the p-value.
double mann_whitney_p(const std::vector<double>& a, const std::vector<double>& b) {
  struct Item {
    double v;
    int group;
  };
  std::vector<Item> all;
  for (double v : a) all.push_back({v, 0});
  for (double v : b) all.push_back({v, 1});
  std::sort(all.begin(), all.end(), [](const Item& x, const Item& y) { return x.v < y.v; });
  const double n1 = static_cast<double>(a.size()), n2 = static_cast<double>(b.size()), n = n1 + n2;
  double rank_sum_a = 0, tie_term = 0;
  for (std::size_t i = 0; i < all.size();) {
    std::size_t j = i;
    while (j < all.size() && all[j].v == all[i].v) ++j;
    const double avg_rank = 0.5 * static_cast<double>(i + 1 + j);  // ranks i+1..j
    const double t = static_cast<double>(j - i);
    tie_term += t * t * t - t;
    for (std::size_t k = i; k < j; ++k)
      if (all[k].group == 0) rank_sum_a += avg_rank;
    i = j;
  }
  const double u = rank_sum_a - n1 * (n1 + 1) / 2;
  const double mean = n1 * n2 / 2;
  const double var = n1 * n2 / 12 * ((n + 1) - tie_term / (n * (n - 1)));
  if (var <= 0) return 1.0;
  const double z = (std::abs(u - mean) - 0.5) / std::sqrt(var);  // continuity correction
  return std::erfc(std::max(z, 0.0) / std::sqrt(2.0));
}

// The statistic itself: identical samples give p = 1, fully separated ones a tiny p.
TEST(MannWhitney, BehavesOnKnownSamples) {
  std::vector<double> a, b;
  for (int i = 0; i < 30; ++i) a.push_back(i), b.push_back(i + 100);
  EXPECT_GT(mann_whitney_p(a, a), 0.99);
  EXPECT_LT(mann_whitney_p(a, b), 1e-9);
}

// Our GA and pagmo's sga give statistically indistinguishable final-best distributions.
TEST(GaVersusPagmoSga, FinalBestDistributionsAgree) {
  const std::vector<std::pair<std::string, pagmo::problem>> problems{
      {"rastrigin", pagmo::problem(pagmo::rastrigin(kDim))},
      {"rosenbrock", pagmo::problem(pagmo::rosenbrock(kDim))}};
  for (const Setting& s : settings()) {
    for (const auto& [pname, prob] : problems) {
      std::vector<double> ours, theirs;
      for (unsigned seed = 1; seed <= kSeeds; ++seed) {
        ours.push_back(ours_final_best(prob, s.ga, seed));
        theirs.push_back(pagmo_final_best(prob, s.ga, seed));
      }
      const double p = mann_whitney_p(ours, theirs);
      const double m_ours = median(ours), m_pagmo = median(theirs);
      std::printf("[ ga-vs-pagmo ] %-30s %-10s median ours %.6g pagmo %.6g ratio %.3f  U-test p = %.4f\n",
                  s.name.c_str(), pname.c_str(), m_ours, m_pagmo, m_ours / m_pagmo, p);
      EXPECT_GT(p, kAlpha) << s.name << " on " << pname;
      EXPECT_LT(m_ours, kMedianFactor * m_pagmo) << s.name << " on " << pname;
      EXPECT_LT(m_pagmo, kMedianFactor * m_ours) << s.name << " on " << pname;
    }
  }
}

}  // namespace
}  // namespace privflock
