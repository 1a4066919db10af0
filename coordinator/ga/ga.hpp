// The genetic algorithm (docs/design.md "The GA"): pagmo 2's `sga` as an ask/tell
// object. The GA proposes chromosomes and is told their scores; it never knows
// how (or where) a candidate is evaluated.
//
// One generation, as the run loop drives it:
//   auto kids = ga.make_offspring();          // selection, crossover, mutation
//   ... evaluate kids (flights) ...
//   ga.reinsert(kid_scores);                   // best M of parents + offspring
//
// Scores are minimised. NaN counts as worse than every number, +inf included
// (pagmo's ordering), so a failed evaluation may be reported as NaN or +inf.
// The operators themselves are in genetic_operators.hpp.
// Not thread-safe: one thread owns a GeneticAlgorithm.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "common/config.hpp"
#include "common/rng.hpp"
#include "coordinator/ga/genetic_operators.hpp"

namespace privflock {

class GeneticAlgorithm {
 public:
  // `lower`/`upper`: the search box, same non-zero length, finite, lower <= upper.
  // `seed`: the only source of randomness (an Rng). Throws ConfigError naming the
  // `ga.*` key and its bad value for a config validate(GaConfig) rejects (the
  // checks an experiment file's `ga` section gets), std::invalid_argument for
  // bad bounds. The GA starts without a population: call set_population().
  GeneticAlgorithm(const GaConfig& config, std::vector<double> lower, std::vector<double> upper,
                   std::uint64_t seed);

  // config.population chromosomes, every gene uniform within its bounds (as
  // pagmo's population constructor). Advances the Rng; changes no other state.
  std::vector<Chromosome> random_population();

  // Sets the parents and their scores (e.g. random_population() once evaluated).
  // Assigns them fresh ids and drops any pending offspring. Throws
  // std::invalid_argument on a wrong count, a wrong length, or a gene that is
  // not finite or outside its bounds (naming the individual, gene and value).
  void set_population(std::vector<Chromosome> chromosomes, std::vector<double> scores);

  // Replaces the parents' scores, chromosomes unchanged (`rescore_parents`).
  // Throws std::logic_error without a population, std::invalid_argument on a
  // wrong count.
  void set_scores(std::vector<double> scores);

  // Selection, crossover and mutation (pagmo sga steps 2-4): config.population
  // offspring, every gene within bounds. They stay pending until reinsert().
  // Throws std::logic_error without a population or with offspring pending.
  std::vector<Chromosome> make_offspring();

  // μ+λ reinsertion (pagmo sga step 7): pool = pending offspring then parents,
  // sorted by score with a stable sort (ties: earlier in the pool first), the
  // first config.population survive, in that order, with their ids. Increments
  // generation(). Throws std::logic_error without pending offspring,
  // std::invalid_argument if the score count differs from the offspring count.
  void reinsert(std::span<const double> offspring_scores);

  // --- Observers. References stay valid until the next mutating call.
  bool has_population() const { return !population_.empty(); }
  bool has_pending_offspring() const { return !offspring_.empty(); }
  const std::vector<Chromosome>& population() const { return population_; }
  const std::vector<double>& scores() const { return scores_; }
  // A unique id per individual ever created (parents from set_population get
  // the next free ids, offspring theirs at make_offspring); survivors keep theirs.
  const std::vector<std::uint64_t>& ids() const { return ids_; }
  const std::vector<Chromosome>& offspring() const { return offspring_; }  // pending, else empty
  const std::vector<std::uint64_t>& offspring_ids() const { return offspring_ids_; }
  // Index of the best parent (lowest score, NaN last, first on ties); throws
  // std::logic_error without a population.
  std::size_t best_index() const;
  const Chromosome& best() const { return population_[best_index()]; }
  double best_score() const { return scores_[best_index()]; }
  // Completed reinsertions.
  int generation() const { return generation_; }
  // generation() >= config().generations.
  bool done() const { return generation_ >= config_.generations; }
  const GaConfig& config() const { return config_; }
  const std::vector<double>& lower() const { return lower_; }
  const std::vector<double>& upper() const { return upper_; }
  const Rng& rng() const { return rng_; }

  // The whole state ("privflock.ga/1"): config (as to_json(GaConfig)), bounds,
  // Rng state, generation, next id, population, scores, ids and pending
  // offspring. Doubles round-trip exactly; scores and the Rng state use
  // common/json_codec.hpp's checkpoint encodings (exact_real, rng_state_to_json).
  nlohmann::json to_json() const;
  // Inverse of to_json(): from_json(g.to_json()) continues exactly as g would.
  // Throws std::invalid_argument (naming the key) on a malformed document and
  // ConfigError on an invalid config.
  static GeneticAlgorithm from_json(const nlohmann::json& j);

 private:
  GeneticAlgorithm() = default;
  void check_scores(std::span<const double> scores, const char* what) const;
  void check_chromosome(const Chromosome& c, const std::string& what) const;
  // from_json's parts, in order.
  void restore_counters(const nlohmann::json& j);
  void restore_population(const nlohmann::json& j);
  void restore_offspring(const nlohmann::json& j);

  GaConfig config_;
  std::vector<double> lower_;
  std::vector<double> upper_;
  Rng rng_;
  int generation_ = 0;
  std::uint64_t next_id_ = 0;
  std::vector<Chromosome> population_;     // (M x dim)
  std::vector<double> scores_;             // (M)
  std::vector<std::uint64_t> ids_;         // (M)
  std::vector<Chromosome> offspring_;      // (M x dim) pending, or empty
  std::vector<std::uint64_t> offspring_ids_;  // (M) or empty
};

}  // namespace privflock
