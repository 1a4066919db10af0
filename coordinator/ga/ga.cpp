// The GA's algorithm: pagmo 2 sga's loop (algorithms/sga.cpp of pagmo 2.18)
// as ask/tell, μ+λ reinsertion, and the checkpoint. The operators it calls are
// in genetic_operators.cpp.
#include "coordinator/ga/ga.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>

#include <nlohmann/json.hpp>

#include "common/json_codec.hpp"

namespace privflock {

using nlohmann::json;

namespace {

constexpr const char* kFormat = "privflock.ga/1";

std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

void validate_bounds(const std::vector<double>& lower, const std::vector<double>& upper) {
  if (lower.empty() || lower.size() != upper.size())
    throw std::invalid_argument("GA bounds must be non-empty and of equal length, got " +
                                std::to_string(lower.size()) + " lower and " + std::to_string(upper.size()) +
                                " upper");
  for (std::size_t g = 0; g < lower.size(); ++g) {
    if (!std::isfinite(lower[g]) || !std::isfinite(upper[g]) || lower[g] > upper[g])
      throw std::invalid_argument("GA bounds for gene " + std::to_string(g) +
                                  " must be finite with lower <= upper, got [" + num(lower[g]) + ", " +
                                  num(upper[g]) + "]");
  }
}

// --- Checkpoint reading. Every error is a std::invalid_argument naming the key.

[[noreturn]] void bad(const std::string& key, const std::string& why) {
  throw std::invalid_argument("GA checkpoint: \"" + key + "\" " + why);
}

const json& at(const json& j, const char* key) {
  if (!j.is_object() || !j.contains(key)) bad(key, "is missing");
  return j.at(key);
}

// The config's keys and types; its ranges are validate()'s.
GaConfig config_from_json(const json& j) {
  try {
    return ga_config_from_json(j, "config");
  } catch (const ConfigError& e) {
    throw std::invalid_argument(std::string("GA checkpoint: ") + e.what());
  }
}

Rng::State rng_from_json(const json& j) {
  try {
    return rng_state_from_json(j, "rng");
  } catch (const CodecError& e) {
    throw std::invalid_argument(std::string("GA checkpoint: ") + e.what());
  }
}

std::vector<double> doubles_from_json(const json& j, const std::string& key) {
  if (!j.is_array()) bad(key, "must be an array");
  std::vector<double> out;
  for (const auto& v : j) {
    if (!v.is_number()) bad(key, "must hold numbers only");
    out.push_back(v.get<double>());
  }
  return out;
}

std::vector<double> scores_from_json(const json& j) {
  if (!j.is_array()) bad("scores", "must be an array");
  std::vector<double> out;
  try {
    for (std::size_t i = 0; i < j.size(); ++i) out.push_back(exact_real_from(j[i], "scores[" + std::to_string(i) + "]"));
  } catch (const CodecError& e) {
    throw std::invalid_argument(std::string("GA checkpoint: ") + e.what());
  }
  return out;
}

std::vector<Chromosome> chromosomes_from_json(const json& j, const std::string& key) {
  if (!j.is_array()) bad(key, "must be an array of arrays");
  std::vector<Chromosome> out;
  for (const auto& c : j) out.push_back(doubles_from_json(c, key));
  return out;
}

std::vector<std::uint64_t> ids_from_json(const json& j, const std::string& key) {
  if (!j.is_array()) bad(key, "must be an array");
  std::vector<std::uint64_t> out;
  for (const auto& v : j) {
    if (!v.is_number_unsigned()) bad(key, "must hold unsigned integers only");
    out.push_back(v.get<std::uint64_t>());
  }
  return out;
}

}  // namespace

GeneticAlgorithm::GeneticAlgorithm(const GaConfig& config, std::vector<double> lower, std::vector<double> upper,
                                   std::uint64_t seed)
    : config_(config), lower_(std::move(lower)), upper_(std::move(upper)), rng_(seed) {
  validate(config_);
  validate_bounds(lower_, upper_);
}

std::vector<Chromosome> GeneticAlgorithm::random_population() {
  std::vector<Chromosome> out(static_cast<std::size_t>(config_.population), Chromosome(lower_.size()));
  for (Chromosome& c : out)
    for (std::size_t g = 0; g < c.size(); ++g) c[g] = ga_ops::uniform_in(lower_[g], upper_[g], rng_);
  return out;
}

void GeneticAlgorithm::check_scores(std::span<const double> scores, const char* what) const {
  if (scores.size() != static_cast<std::size_t>(config_.population))
    throw std::invalid_argument(std::string(what) + ": expected " + std::to_string(config_.population) +
                                " scores, got " + std::to_string(scores.size()));
}

void GeneticAlgorithm::check_chromosome(const Chromosome& c, const std::string& what) const {
  if (c.size() != lower_.size())
    throw std::invalid_argument(what + " has " + std::to_string(c.size()) + " genes, expected " +
                                std::to_string(lower_.size()));
  for (std::size_t g = 0; g < c.size(); ++g) {
    if (!(c[g] >= lower_[g] && c[g] <= upper_[g]))
      throw std::invalid_argument(what + " gene " + std::to_string(g) + " must be in [" + num(lower_[g]) + ", " +
                                  num(upper_[g]) + "], got " + num(c[g]));
  }
}

void GeneticAlgorithm::set_population(std::vector<Chromosome> chromosomes, std::vector<double> scores) {
  const auto m = static_cast<std::size_t>(config_.population);
  if (chromosomes.size() != m)
    throw std::invalid_argument("set_population: expected " + std::to_string(m) + " chromosomes, got " +
                                std::to_string(chromosomes.size()));
  check_scores(scores, "set_population");
  for (std::size_t i = 0; i < m; ++i) check_chromosome(chromosomes[i], "set_population: chromosome " + std::to_string(i));
  population_ = std::move(chromosomes);
  scores_ = std::move(scores);
  ids_.resize(m);
  for (auto& id : ids_) id = next_id_++;
  offspring_.clear();
  offspring_ids_.clear();
}

void GeneticAlgorithm::set_scores(std::vector<double> scores) {
  if (!has_population()) throw std::logic_error("set_scores: no population yet");
  check_scores(scores, "set_scores");
  scores_ = std::move(scores);
}

std::vector<Chromosome> GeneticAlgorithm::make_offspring() {
  if (!has_population()) throw std::logic_error("make_offspring: no population yet");
  if (has_pending_offspring()) throw std::logic_error("make_offspring: offspring pending; call reinsert first");
  const auto s = static_cast<std::size_t>(config_.selection_param);
  const std::vector<std::size_t> picked = config_.selection == Selection::truncated
                                              ? ga_ops::select_truncated(scores_, s)
                                              : ga_ops::select_tournament(scores_, s, rng_);
  std::vector<Chromosome> x;
  x.reserve(picked.size());
  for (std::size_t i : picked) x.push_back(population_[i]);

  if (config_.crossover == Crossover::single_point)
    ga_ops::crossover_single_point(x, config_.crossover_probability, rng_);
  else
    ga_ops::crossover_sbx(x, lower_, upper_, config_.crossover_probability, config_.eta_c, rng_);

  if (config_.mutation == Mutation::uniform)
    ga_ops::mutate_uniform(x, lower_, upper_, config_.mutation_probability, rng_);
  else
    ga_ops::mutate_polynomial(x, lower_, upper_, config_.mutation_probability, config_.eta_m, rng_);

  offspring_ = x;
  offspring_ids_.resize(x.size());
  for (auto& id : offspring_ids_) id = next_id_++;
  return x;
}

void GeneticAlgorithm::reinsert(std::span<const double> offspring_scores) {
  if (!has_pending_offspring()) throw std::logic_error("reinsert: no pending offspring; call make_offspring first");
  check_scores(offspring_scores, "reinsert");
  const std::size_t m = population_.size();
  // Pool order as pagmo: offspring 0..m-1, then parents m..2m-1.
  std::vector<double> pool_scores(offspring_scores.begin(), offspring_scores.end());
  pool_scores.insert(pool_scores.end(), scores_.begin(), scores_.end());
  std::vector<std::size_t> order(2 * m);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return ga_ops::score_less(pool_scores[a], pool_scores[b]); });
  std::vector<Chromosome> next(m);
  std::vector<double> next_scores(m);
  std::vector<std::uint64_t> next_ids(m);
  for (std::size_t i = 0; i < m; ++i) {
    const std::size_t k = order[i];
    next[i] = k < m ? std::move(offspring_[k]) : std::move(population_[k - m]);
    next_scores[i] = pool_scores[k];
    next_ids[i] = k < m ? offspring_ids_[k] : ids_[k - m];
  }
  population_ = std::move(next);
  scores_ = std::move(next_scores);
  ids_ = std::move(next_ids);
  offspring_.clear();
  offspring_ids_.clear();
  ++generation_;
}

std::size_t GeneticAlgorithm::best_index() const {
  if (!has_population()) throw std::logic_error("best_index: no population yet");
  std::size_t best = 0;
  for (std::size_t i = 1; i < scores_.size(); ++i)
    if (ga_ops::score_less(scores_[i], scores_[best])) best = i;
  return best;
}

json GeneticAlgorithm::to_json() const {
  json j;
  j["format"] = kFormat;
  j["config"] = privflock::to_json(config_);
  j["lower"] = lower_;
  j["upper"] = upper_;
  j["rng"] = rng_state_to_json(rng_.state());
  j["generation"] = generation_;
  j["next_id"] = next_id_;
  j["population"] = population_;
  json scores = json::array();
  for (double s : scores_) scores.push_back(exact_real(s));
  j["scores"] = scores;
  j["ids"] = ids_;
  j["offspring"] = offspring_;
  j["offspring_ids"] = offspring_ids_;
  return j;
}

GeneticAlgorithm GeneticAlgorithm::from_json(const json& j) {
  const auto& format = at(j, "format");
  if (!format.is_string() || format.get<std::string>() != kFormat) bad("format", std::string("must be \"") + kFormat + "\"");
  GeneticAlgorithm ga;
  ga.config_ = config_from_json(at(j, "config"));
  validate(ga.config_);
  ga.lower_ = doubles_from_json(at(j, "lower"), "lower");
  ga.upper_ = doubles_from_json(at(j, "upper"), "upper");
  validate_bounds(ga.lower_, ga.upper_);
  ga.rng_.set_state(rng_from_json(at(j, "rng")));
  ga.restore_counters(j);
  ga.restore_population(j);
  ga.restore_offspring(j);
  return ga;
}

void GeneticAlgorithm::restore_counters(const json& j) {
  const auto& gen = at(j, "generation");
  if (!gen.is_number_integer() || gen.get<long long>() < 0) bad("generation", "must be a non-negative integer");
  generation_ = gen.get<int>();
  const auto& next_id = at(j, "next_id");
  if (!next_id.is_number_unsigned()) bad("next_id", "must be an unsigned integer");
  next_id_ = next_id.get<std::uint64_t>();
}

// Parents, scores and ids; none of them before the first set_population().
void GeneticAlgorithm::restore_population(const json& j) {
  std::vector<Chromosome> pop = chromosomes_from_json(at(j, "population"), "population");
  std::vector<double> scores = scores_from_json(at(j, "scores"));
  std::vector<std::uint64_t> ids = ids_from_json(at(j, "ids"), "ids");
  if (pop.empty()) {
    if (!scores.empty() || !ids.empty()) bad("scores", "must be empty without a population");
    return;
  }
  // Reuses set_population's checks, then restores the recorded ids.
  const std::uint64_t saved_next = next_id_;
  set_population(std::move(pop), std::move(scores));
  next_id_ = saved_next;
  if (ids.size() != population_.size()) bad("ids", "must hold one id per individual");
  ids_ = std::move(ids);
}

// Offspring made but not yet reinserted, with their ids.
void GeneticAlgorithm::restore_offspring(const json& j) {
  std::vector<Chromosome> kids = chromosomes_from_json(at(j, "offspring"), "offspring");
  std::vector<std::uint64_t> kid_ids = ids_from_json(at(j, "offspring_ids"), "offspring_ids");
  if (kids.empty()) {
    if (!kid_ids.empty()) bad("offspring_ids", "must be empty without offspring");
    return;
  }
  if (!has_population()) bad("offspring", "must be empty without a population");
  const auto m = static_cast<std::size_t>(config_.population);
  if (kids.size() != m || kid_ids.size() != m) bad("offspring", "must hold one chromosome and id per slot");
  for (std::size_t i = 0; i < m; ++i) check_chromosome(kids[i], "GA checkpoint: offspring " + std::to_string(i));
  offspring_ = std::move(kids);
  offspring_ids_ = std::move(kid_ids);
}

}  // namespace privflock
