// Shared by the GA's tests: the gene box, a cheap objective, a started GA, and
// checks on chromosomes.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "common/chromosome.hpp"
#include "coordinator/ga/ga.hpp"

namespace privflock::ga_testing {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
inline constexpr double kInf = std::numeric_limits<double>::infinity();

inline std::vector<double> gene_lower() {
  std::vector<double> v;
  for (const auto& g : kGeneSchema) v.push_back(g.lower);
  return v;
}
inline std::vector<double> gene_upper() {
  std::vector<double> v;
  for (const auto& g : kGeneSchema) v.push_back(g.upper);
  return v;
}

// Shifted sphere on the gene box: a cheap deterministic objective.
inline double sphere(const Chromosome& c, const std::vector<double>& lo, const std::vector<double>& hi) {
  double s = 0;
  for (std::size_t g = 0; g < c.size(); ++g) {
    const double t = (c[g] - (0.3 * lo[g] + 0.7 * hi[g])) / (hi[g] - lo[g]);
    s += t * t;
  }
  return s;
}

inline std::vector<double> evaluate(const std::vector<Chromosome>& x, const GeneticAlgorithm& ga) {
  std::vector<double> f;
  for (const auto& c : x) f.push_back(sphere(c, ga.lower(), ga.upper()));
  return f;
}

inline GeneticAlgorithm started(const GaConfig& cfg, std::uint64_t seed) {
  GeneticAlgorithm ga(cfg, gene_lower(), gene_upper(), seed);
  auto x = ga.random_population();
  auto f = evaluate(x, ga);
  ga.set_population(std::move(x), std::move(f));
  return ga;
}

inline void run_generations(GeneticAlgorithm& ga, int n) {
  for (int i = 0; i < n; ++i) {
    auto kids = ga.make_offspring();
    ga.reinsert(evaluate(kids, ga));
  }
}

// Parents spread over the box, a quarter of the genes sitting exactly on a bound.
inline std::vector<Chromosome> random_parents(std::size_t n, const std::vector<double>& lo,
                                              const std::vector<double>& hi, Rng& rng) {
  std::vector<Chromosome> x(n, Chromosome(lo.size()));
  for (auto& c : x)
    for (std::size_t g = 0; g < c.size(); ++g) {
      const double u = rng.uniform();
      c[g] = u < 0.125 ? lo[g] : u < 0.25 ? hi[g] : rng.uniform(lo[g], hi[g]);
    }
  return x;
}

inline void expect_in_bounds(const std::vector<Chromosome>& x, const std::vector<double>& lo,
                             const std::vector<double>& hi) {
  for (const auto& c : x) {
    ASSERT_EQ(c.size(), lo.size());
    for (std::size_t g = 0; g < c.size(); ++g) {
      ASSERT_TRUE(std::isfinite(c[g]));
      ASSERT_GE(c[g], lo[g]);
      ASSERT_LE(c[g], hi[g]);
    }
  }
}

inline std::vector<GaConfig> all_operator_combinations() {
  std::vector<GaConfig> out;
  for (auto sel : {Selection::truncated, Selection::tournament})
    for (auto cx : {Crossover::single_point, Crossover::sbx})
      for (auto mu : {Mutation::uniform, Mutation::polynomial}) {
        GaConfig c;
        c.selection = sel;
        c.selection_param = sel == Selection::truncated ? 3 : 2;
        c.crossover = cx;
        c.mutation = mu;
        c.mutation_probability = 0.3;
        out.push_back(c);
      }
  return out;
}

}  // namespace privflock::ga_testing
