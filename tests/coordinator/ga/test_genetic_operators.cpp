// Tests for coordinator/ga/genetic_operators.*: pagmo sga's selection,
// crossover and mutation, one operator at a time (bounds, distributions, ties).
#include "coordinator/ga/genetic_operators.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "tests/coordinator/ga/ga_test_support.hpp"

namespace privflock {
namespace {

using namespace ga_testing;
using ga_ops::crossover_sbx;
using ga_ops::crossover_single_point;
using ga_ops::mutate_polynomial;
using ga_ops::mutate_uniform;
using ga_ops::select_tournament;
using ga_ops::select_truncated;

// Every operator, and whole generations of every combination, keep genes within bounds.
TEST(GaOperators, KeepGenesWithinBounds) {
  const auto lo = gene_lower(), hi = gene_upper();
  Rng rng(7);
  for (int rep = 0; rep < 2000; ++rep) {
    auto x = random_parents(10, lo, hi, rng);
    crossover_single_point(x, 1.0, rng);
    expect_in_bounds(x, lo, hi);
    crossover_sbx(x, lo, hi, 1.0, 1.0 + 99.0 * rng.uniform(), rng);
    expect_in_bounds(x, lo, hi);
    mutate_uniform(x, lo, hi, 0.5, rng);
    expect_in_bounds(x, lo, hi);
    mutate_polynomial(x, lo, hi, 1.0, 1.0 + 99.0 * rng.uniform(), rng);
    expect_in_bounds(x, lo, hi);
  }
  for (const GaConfig& cfg : all_operator_combinations()) {
    GeneticAlgorithm ga = started(cfg, 3);
    for (int gen = 0; gen < 200; ++gen) {
      auto kids = ga.make_offspring();
      expect_in_bounds(kids, lo, hi);
      ga.reinsert(evaluate(kids, ga));
      expect_in_bounds(ga.population(), lo, hi);
    }
  }
}

// Truncated selection repeats the best `param_s` cyclically, best first; NaN ranks last; ties by index.
TEST(GaOperators, TruncatedSelectionPicksBestCyclically) {
  const std::vector<double> f{5, 1, kNaN, 3, 0.5, 9, 3, kInf, 2, 7};
  EXPECT_EQ(select_truncated(f, 3), (std::vector<std::size_t>{4, 1, 8, 4, 1, 8, 4, 1, 8, 4}));
  EXPECT_EQ(select_truncated(f, 5), (std::vector<std::size_t>{4, 1, 8, 3, 6, 4, 1, 8, 3, 6}));
  EXPECT_EQ(select_truncated(f, 10), (std::vector<std::size_t>{4, 1, 8, 3, 6, 0, 9, 5, 7, 2}));
  EXPECT_EQ(select_truncated(f, 1), std::vector<std::size_t>(10, 4));
}

// Tournament of the whole population always returns the best; size 1 is uniform over individuals.
TEST(GaOperators, TournamentSelectionReturnsBestOfItsGroup) {
  const std::vector<double> f{5, 1, 4, 3, 0.5, 9, 3, 8, 2, 7};
  Rng rng(11);
  EXPECT_EQ(select_tournament(f, 10, rng), std::vector<std::size_t>(10, 4));
  std::vector<int> count(10, 0);
  for (int rep = 0; rep < 2000; ++rep)
    for (std::size_t i : select_tournament(f, 1, rng)) ++count[i];
  for (int c : count) EXPECT_NEAR(c, 2000, 5 * std::sqrt(20000 * 0.1 * 0.9));
  // Size 2: the worst individual can never win; the best wins P = 1 - (9/10)(8/9) = 0.2 of slots.
  std::vector<int> wins(10, 0);
  for (int rep = 0; rep < 2000; ++rep)
    for (std::size_t i : select_tournament(f, 2, rng)) ++wins[i];
  EXPECT_EQ(wins[5], 0);
  EXPECT_NEAR(wins[4], 20000 * 0.2, 5 * std::sqrt(20000 * 0.2 * 0.8));
}

// Single-point crossover: each child keeps its head and takes the tail from one other parent.
TEST(GaOperators, SinglePointCrossoverSwapsTails) {
  const std::size_t n = 10, dim = 16;
  Rng rng(5);
  int crossed = 0, total = 0;
  std::vector<int> cut_count(dim, 0);
  for (int rep = 0; rep < 2000; ++rep) {
    std::vector<Chromosome> x(n, Chromosome(dim));
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t g = 0; g < dim; ++g) x[i][g] = 100.0 * static_cast<double>(i) + static_cast<double>(g);
    crossover_single_point(x, 0.9, rng);
    for (std::size_t i = 0; i < n; ++i) {
      ++total;
      std::size_t cut = 0;  // first gene not from parent i
      while (cut < dim && x[i][cut] == 100.0 * static_cast<double>(i) + static_cast<double>(cut)) ++cut;
      if (cut == dim) continue;  // not crossed
      ++crossed;
      ++cut_count[cut];
      const double partner = std::floor(x[i][cut] / 100.0);
      ASSERT_NE(partner, static_cast<double>(i));
      for (std::size_t g = cut; g < dim; ++g) ASSERT_EQ(x[i][g], 100.0 * partner + static_cast<double>(g));
    }
  }
  EXPECT_NEAR(static_cast<double>(crossed) / total, 0.9, 5 * std::sqrt(0.9 * 0.1 / total));
  for (int c : cut_count) EXPECT_NEAR(c, crossed / 16.0, 5 * std::sqrt(crossed / 16.0));
  // cr = 0: nothing changes.
  auto x = random_parents(n, gene_lower(), gene_upper(), rng);
  const auto before = x;
  crossover_single_point(x, 0.0, rng);
  EXPECT_EQ(x, before);
}

// SBX with cr = 1: each crossed gene pair keeps its sum (children symmetric about the parents' mean).
TEST(GaOperators, SbxCrossoverIsSymmetricAboutParentsMean) {
  const std::vector<double> lo(16, -1e6), hi(16, 1e6);  // wide: no clamping
  Rng rng(9);
  for (int rep = 0; rep < 500; ++rep) {
    std::vector<Chromosome> x(2, Chromosome(16));
    for (auto& c : x)
      for (auto& v : c) v = rng.uniform(-1.0, 1.0);
    const auto before = x;
    crossover_sbx(x, lo, hi, 1.0, 2.0, rng);
    for (std::size_t g = 0; g < 16; ++g)
      EXPECT_NEAR(x[0][g] + x[1][g], before[0][g] + before[1][g], 1e-9);
  }
  // cr = 0: pairs are shuffled but unchanged as a set.
  auto x = random_parents(10, gene_lower(), gene_upper(), rng);
  auto before = x;
  crossover_sbx(x, gene_lower(), gene_upper(), 0.0, 1.0, rng);
  std::sort(x.begin(), x.end());
  std::sort(before.begin(), before.end());
  EXPECT_EQ(x, before);
}

// Both mutations change each gene with probability m (Binomial count), within 5 standard deviations.
TEST(GaOperators, MutationRateMatchesProbability) {
  const auto lo = gene_lower(), hi = gene_upper();
  for (int kind = 0; kind < 2; ++kind) {
    for (double m : {0.02, 0.3}) {
      Rng rng(100 + kind);
      long changed = 0, genes = 0;
      std::vector<long> per_gene(16, 0);
      for (int rep = 0; rep < 2000; ++rep) {
        std::vector<Chromosome> x(10, Chromosome(16));
        for (auto& c : x)
          for (std::size_t g = 0; g < 16; ++g) c[g] = rng.uniform(lo[g], hi[g]);
        const auto before = x;
        if (kind == 0) mutate_uniform(x, lo, hi, m, rng);
        else mutate_polynomial(x, lo, hi, m, 1.0, rng);
        for (std::size_t i = 0; i < x.size(); ++i)
          for (std::size_t g = 0; g < 16; ++g) {
            ++genes;
            if (x[i][g] != before[i][g]) ++changed, ++per_gene[g];
          }
      }
      const double n = static_cast<double>(genes);
      EXPECT_NEAR(static_cast<double>(changed), n * m, 5 * std::sqrt(n * m * (1 - m))) << "kind " << kind;
      for (long c : per_gene) EXPECT_NEAR(static_cast<double>(c), n / 16 * m, 5 * std::sqrt(n / 16 * m * (1 - m)));
    }
  }
}

// Uniform mutation redraws uniformly over the whole box (mean and spread of a uniform).
TEST(GaOperators, UniformMutationSamplesTheBox) {
  const std::vector<double> lo(16, -2.0), hi(16, 6.0);
  Rng rng(13);
  double sum = 0, sum2 = 0;
  long n = 0;
  for (int rep = 0; rep < 2000; ++rep) {
    std::vector<Chromosome> x(10, Chromosome(16, 0.0));
    mutate_uniform(x, lo, hi, 1.0, rng);
    for (const auto& c : x)
      for (double v : c) sum += v, sum2 += v * v, ++n;
  }
  const double mean = sum / n, var = sum2 / n - mean * mean;
  EXPECT_NEAR(mean, 2.0, 0.02);
  EXPECT_NEAR(var, 64.0 / 12.0, 0.05);
}

}  // namespace
}  // namespace privflock
