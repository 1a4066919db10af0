// pagmo 2 sga's operators (utils/genetic_operators.cpp and the selection in
// algorithms/sga.cpp of pagmo 2.18), re-implemented on privflock::Rng. The order of random draws
// follows pagmo's where that is natural, but the streams differ (pagmo uses
// std::mt19937 and <random> distributions), so only distributions agree.
#include "coordinator/ga/genetic_operators.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <utility>

namespace privflock {

namespace ga_ops {

bool score_less(double a, double b) {
  if (std::isnan(a)) return false;
  if (std::isnan(b)) return true;
  return a < b;
}

double uniform_in(double lo, double hi, Rng& rng) {
  if (lo == hi) return lo;
  return std::clamp(rng.uniform(lo, hi), lo, hi);
}

namespace {

// In-place Fisher-Yates shuffle (any permutation of the input is equally likely).
template <typename T>
void shuffle(std::vector<T>& v, Rng& rng) {
  for (std::size_t i = v.size(); i > 1; --i) {
    const std::size_t j = static_cast<std::size_t>(rng.below(i));
    std::swap(v[i - 1], v[j]);
  }
}

void clamp_to_bounds(Chromosome& c, std::span<const double> lower, std::span<const double> upper) {
  for (std::size_t g = 0; g < c.size(); ++g) c[g] = std::clamp(c[g], lower[g], upper[g]);
}

// Binomial(n, p) as n Bernoulli trials.
std::size_t binomial(std::size_t n, double p, Rng& rng) {
  std::size_t k = 0;
  for (std::size_t i = 0; i < n; ++i) k += rng.uniform() < p ? 1 : 0;
  return k;
}

// Shared skeleton of both mutations: pagmo shuffles one index array per
// chromosome (kept across chromosomes) and mutates its first N entries.
template <typename MutateGene>
void mutate(std::vector<Chromosome>& x, std::span<const double> lower, std::span<const double> upper, double m,
            Rng& rng, MutateGene&& mutate_gene) {
  const std::size_t dim = x.front().size();
  std::vector<std::size_t> genes(dim);
  std::iota(genes.begin(), genes.end(), std::size_t{0});
  for (Chromosome& c : x) {
    shuffle(genes, rng);
    const std::size_t n = binomial(dim, m, rng);
    for (std::size_t j = 0; j < n; ++j) mutate_gene(c, genes[j]);
    clamp_to_bounds(c, lower, upper);
  }
}

}  // namespace

std::vector<std::size_t> select_truncated(std::span<const double> scores, std::size_t best) {
  if (best == 0 || best > scores.size()) throw std::invalid_argument("select_truncated: best out of range");
  std::vector<std::size_t> order(scores.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return score_less(scores[a], scores[b]); });
  std::vector<std::size_t> out(scores.size());
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = order[i % best];
  return out;
}

std::vector<std::size_t> select_tournament(std::span<const double> scores, std::size_t size, Rng& rng) {
  const std::size_t n = scores.size();
  if (size == 0 || size > n) throw std::invalid_argument("select_tournament: size out of range");
  std::vector<std::size_t> idx(n);
  std::iota(idx.begin(), idx.end(), std::size_t{0});
  std::vector<std::size_t> out(n);
  for (std::size_t slot = 0; slot < n; ++slot) {
    for (std::size_t i = 0; i < size; ++i) {
      const std::size_t k = i + static_cast<std::size_t>(rng.below(n - i));
      std::swap(idx[k], idx[i]);
    }
    std::size_t winner = idx[0];
    for (std::size_t i = 1; i < size; ++i) {
      if (score_less(scores[idx[i]], scores[winner])) winner = idx[i];
    }
    out[slot] = winner;
  }
  return out;
}

void crossover_single_point(std::vector<Chromosome>& x, double cr, Rng& rng) {
  const std::size_t n = x.size();
  if (n < 2) throw std::invalid_argument("crossover_single_point: needs at least 2 chromosomes");
  const std::size_t dim = x.front().size();
  const std::vector<Chromosome> before = x;
  // all[0] is always the current child; all[1..n-1] are the other indices.
  std::vector<std::size_t> all(n);
  std::iota(all.begin(), all.end(), std::size_t{0});
  for (std::size_t i = 0; i < n; ++i) {
    std::swap(all[0], all[i]);
    const std::size_t partner = all[1 + static_cast<std::size_t>(rng.below(n - 1))];
    if (rng.uniform() < cr) {
      const std::size_t cut = static_cast<std::size_t>(rng.below(dim));
      for (std::size_t g = cut; g < dim; ++g) x[i][g] = before[partner][g];
    }
  }
}

void crossover_sbx(std::vector<Chromosome>& x, std::span<const double> lower, std::span<const double> upper,
                   double cr, double eta_c, Rng& rng) {
  if (x.size() % 2 != 0) throw std::invalid_argument("crossover_sbx: needs an even number of chromosomes");
  shuffle(x, rng);
  const std::size_t dim = x.front().size();
  for (std::size_t p = 0; p + 1 < x.size(); p += 2) {
    if (!(rng.uniform() < cr)) continue;
    Chromosome& a = x[p];
    Chromosome& b = x[p + 1];
    for (std::size_t g = 0; g < dim; ++g) {
      if (!(rng.uniform() < 0.5) || !(std::abs(a[g] - b[g]) > 1e-14) || lower[g] == upper[g]) continue;
      const double y1 = std::min(a[g], b[g]);
      const double y2 = std::max(a[g], b[g]);
      const double r = rng.uniform();
      const double beta = 1.0 + 2.0 * (y1 - lower[g]) / (y2 - y1);
      const double alpha = 2.0 - std::pow(beta, -(eta_c + 1.0));
      const double betaq = r < 1.0 / alpha ? std::pow(r * alpha, 1.0 / (eta_c + 1.0))
                                           : std::pow(1.0 / (2.0 - r * alpha), 1.0 / (eta_c + 1.0));
      const double c1 = std::clamp(0.5 * ((y1 + y2) - betaq * (y2 - y1)), lower[g], upper[g]);
      const double c2 = std::clamp(0.5 * ((y1 + y2) + betaq * (y2 - y1)), lower[g], upper[g]);
      if (rng.uniform() < 0.5) {
        a[g] = c1;
        b[g] = c2;
      } else {
        a[g] = c2;
        b[g] = c1;
      }
    }
  }
}

void mutate_uniform(std::vector<Chromosome>& x, std::span<const double> lower, std::span<const double> upper,
                    double m, Rng& rng) {
  mutate(x, lower, upper, m, rng,
         [&](Chromosome& c, std::size_t g) { c[g] = uniform_in(lower[g], upper[g], rng); });
}

void mutate_polynomial(std::vector<Chromosome>& x, std::span<const double> lower, std::span<const double> upper,
                       double m, double eta_m, Rng& rng) {
  mutate(x, lower, upper, m, rng, [&](Chromosome& c, std::size_t g) {
    const double u = rng.uniform();
    if (u <= 0.5) {
      const double delta_l = std::pow(2.0 * u, 1.0 / (1.0 + eta_m)) - 1.0;
      c[g] += delta_l * (c[g] - lower[g]);
    } else {
      const double delta_r = 1.0 - std::pow(2.0 * (1.0 - u), 1.0 / (1.0 + eta_m));
      c[g] += delta_r * (upper[g] - c[g]);
    }
  });
}

}  // namespace ga_ops

}  // namespace privflock
