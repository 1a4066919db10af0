// The genetic operators of pagmo 2's `sga`, one call per generation step:
// selection, crossover, mutation. GeneticAlgorithm (ga.hpp) strings them
// together; they are public so tests can check each one's distribution.
//
// Every `x` is a non-empty set of equally long chromosomes; bounds have that
// length. Scores are minimised, NaN counting as worse than every number.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "common/rng.hpp"

namespace privflock {

using Chromosome = std::vector<double>;  // one gene vector, length = dimension

namespace ga_ops {

// Strict weak order on scores: ordinary `<`, NaN after every number.
bool score_less(double a, double b);

// Uniform in [lo, hi]; lo when the bounds are equal (then no draw, as pagmo).
double uniform_in(double lo, double hi, Rng& rng);

// Truncated selection: indices of the `best` lowest scores (stable on ties),
// repeated cyclically to fill scores.size() slots. 1 <= best <= scores.size().
std::vector<std::size_t> select_truncated(std::span<const double> scores, std::size_t best);

// Tournament selection: one tournament per slot (scores.size() slots), each over
// `size` distinct individuals drawn by a partial Fisher-Yates shuffle of an index
// array kept across the tournaments; the lowest score wins, the first drawn on ties.
std::vector<std::size_t> select_tournament(std::span<const double> scores, std::size_t size, Rng& rng);

// Single-point crossover: each x[i] picks a partner uniformly among the others
// (from the set as it was before this call); with probability `cr` a cut n is
// drawn uniformly in [0, dim) and genes n..dim-1 are copied from the partner.
// One child per slot. Needs x.size() >= 2.
void crossover_single_point(std::vector<Chromosome>& x, double cr, Rng& rng);

// SBX (pagmo's variant): shuffles x, then crosses the pairs (0,1), (2,3), ...
// with probability `cr`, each gene with probability 1/2 (when the parents differ
// by more than 1e-14 and the bounds are not equal); children clamped to bounds.
// Needs an even x.size().
void crossover_sbx(std::vector<Chromosome>& x, std::span<const double> lower, std::span<const double> upper,
                   double cr, double eta_c, Rng& rng);

// Uniform mutation: per chromosome, a Binomial(dim, m) number of distinct genes
// (chosen by shuffling) are redrawn uniformly within their bounds; then every
// gene is clamped to its bounds.
void mutate_uniform(std::vector<Chromosome>& x, std::span<const double> lower, std::span<const double> upper,
                    double m, Rng& rng);

// Polynomial mutation (pagmo sga's form, distribution index eta_m): genes chosen
// as in mutate_uniform move towards a bound by a polynomially distributed
// fraction of the distance; then every gene is clamped to its bounds.
void mutate_polynomial(std::vector<Chromosome>& x, std::span<const double> lower, std::span<const double> upper,
                       double m, double eta_m, Rng& rng);

}  // namespace ga_ops

}  // namespace privflock
