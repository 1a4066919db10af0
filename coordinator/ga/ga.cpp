// The GA's algorithm: pagmo 2 sga's loop (algorithms/sga.cpp of pagmo 2.18)
// as ask/tell, μ+λ reinsertion, and the checkpoint. The operators it calls are
// in genetic_operators.cpp.
#include "coordinator/ga/ga.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>

#include <nlohmann/json.hpp>

namespace privflock {

namespace {

std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

[[noreturn]] void config_error(const std::string& key, const std::string& rule, const std::string& got) {
  throw ConfigError("ga." + key + " must be " + rule + ", got " + got);
}

void validate_config(const GaConfig& c) {
  if (c.population < 2 || c.population > 10000) config_error("population", "in [2, 10000]", std::to_string(c.population));
  if (c.generations < 0) config_error("generations", ">= 0", std::to_string(c.generations));
  if (c.selection_param < 1 || c.selection_param > c.population)
    config_error("selection_param", "in [1, population = " + std::to_string(c.population) + "]",
                 std::to_string(c.selection_param));
  if (!(c.crossover_probability >= 0.0 && c.crossover_probability <= 1.0))
    config_error("crossover_probability", "in [0, 1]", num(c.crossover_probability));
  if (!(c.mutation_probability >= 0.0 && c.mutation_probability <= 1.0))
    config_error("mutation_probability", "in [0, 1]", num(c.mutation_probability));
  if (!(c.eta_c >= 1.0 && c.eta_c <= 100.0)) config_error("eta_c", "in [1, 100]", num(c.eta_c));
  if (!(c.eta_m >= 1.0 && c.eta_m <= 100.0)) config_error("eta_m", "in [1, 100]", num(c.eta_m));
  if (c.crossover == Crossover::sbx && c.population % 2 != 0)
    config_error("population", "even when crossover is \"sbx\"", std::to_string(c.population));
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

const char* selection_name(Selection s) { return s == Selection::truncated ? "truncated" : "tournament"; }
const char* crossover_name(Crossover c) { return c == Crossover::single_point ? "single" : "sbx"; }
const char* mutation_name(Mutation m) { return m == Mutation::uniform ? "uniform" : "polynomial"; }

std::string hex64(std::uint64_t v) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "0x%016llx", static_cast<unsigned long long>(v));
  return buf;
}

[[noreturn]] void bad(const std::string& key, const std::string& why) {
  throw std::invalid_argument("GA checkpoint: \"" + key + "\" " + why);
}

const nlohmann::json& at(const nlohmann::json& j, const char* key) {
  if (!j.is_object() || !j.contains(key)) bad(key, "is missing");
  return j.at(key);
}

std::uint64_t parse_hex64(const nlohmann::json& j, const std::string& key) {
  if (!j.is_string()) bad(key, "must be a hex string");
  const std::string s = j.get<std::string>();
  if (s.size() != 18 || s.compare(0, 2, "0x") != 0) bad(key, "must look like 0x + 16 hex digits, got " + s);
  std::size_t used = 0;
  const unsigned long long v = std::stoull(s.substr(2), &used, 16);
  if (used != 16) bad(key, "must look like 0x + 16 hex digits, got " + s);
  return v;
}

nlohmann::json score_to_json(double s) {
  if (std::isnan(s)) return "nan";
  if (std::isinf(s)) return s > 0 ? "inf" : "-inf";
  return s;
}

double score_from_json(const nlohmann::json& j, const std::string& key) {
  if (j.is_number()) return j.get<double>();
  if (j.is_string()) {
    const std::string s = j.get<std::string>();
    if (s == "nan") return std::nan("");
    if (s == "inf") return std::numeric_limits<double>::infinity();
    if (s == "-inf") return -std::numeric_limits<double>::infinity();
  }
  bad(key, "must be a number or \"nan\"/\"inf\"/\"-inf\"");
}

std::vector<double> doubles_from_json(const nlohmann::json& j, const std::string& key) {
  if (!j.is_array()) bad(key, "must be an array");
  std::vector<double> out;
  for (const auto& v : j) {
    if (!v.is_number()) bad(key, "must hold numbers only");
    out.push_back(v.get<double>());
  }
  return out;
}

std::vector<Chromosome> chromosomes_from_json(const nlohmann::json& j, const std::string& key) {
  if (!j.is_array()) bad(key, "must be an array of arrays");
  std::vector<Chromosome> out;
  for (const auto& c : j) out.push_back(doubles_from_json(c, key));
  return out;
}

std::vector<std::uint64_t> ids_from_json(const nlohmann::json& j, const std::string& key) {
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
  validate_config(config_);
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

void GeneticAlgorithm::set_population(std::vector<Chromosome> chromosomes, std::vector<double> scores) {
  const auto m = static_cast<std::size_t>(config_.population);
  if (chromosomes.size() != m)
    throw std::invalid_argument("set_population: expected " + std::to_string(m) + " chromosomes, got " +
                                std::to_string(chromosomes.size()));
  check_scores(scores, "set_population");
  for (std::size_t i = 0; i < m; ++i) {
    if (chromosomes[i].size() != lower_.size())
      throw std::invalid_argument("set_population: chromosome " + std::to_string(i) + " has " +
                                  std::to_string(chromosomes[i].size()) + " genes, expected " +
                                  std::to_string(lower_.size()));
    for (std::size_t g = 0; g < lower_.size(); ++g) {
      const double v = chromosomes[i][g];
      if (!(v >= lower_[g] && v <= upper_[g]))
        throw std::invalid_argument("set_population: chromosome " + std::to_string(i) + " gene " +
                                    std::to_string(g) + " must be in [" + num(lower_[g]) + ", " +
                                    num(upper_[g]) + "], got " + num(v));
    }
  }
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

nlohmann::json GeneticAlgorithm::to_json() const {
  nlohmann::json j;
  j["format"] = "privflock.ga/1";
  j["config"] = {{"population", config_.population},
                 {"generations", config_.generations},
                 {"selection", selection_name(config_.selection)},
                 {"selection_param", config_.selection_param},
                 {"crossover", crossover_name(config_.crossover)},
                 {"crossover_probability", config_.crossover_probability},
                 {"eta_c", config_.eta_c},
                 {"mutation", mutation_name(config_.mutation)},
                 {"mutation_probability", config_.mutation_probability},
                 {"eta_m", config_.eta_m},
                 {"rescore_parents", config_.rescore_parents}};
  j["lower"] = lower_;
  j["upper"] = upper_;
  const Rng::State st = rng_.state();
  j["rng"] = {{"words", {hex64(st.words[0]), hex64(st.words[1]), hex64(st.words[2]), hex64(st.words[3])}},
              {"has_spare", st.has_spare},
              {"spare_bits", hex64(std::bit_cast<std::uint64_t>(st.spare))}};
  j["generation"] = generation_;
  j["next_id"] = next_id_;
  j["population"] = population_;
  nlohmann::json scores = nlohmann::json::array();
  for (double s : scores_) scores.push_back(score_to_json(s));
  j["scores"] = scores;
  j["ids"] = ids_;
  j["offspring"] = offspring_;
  j["offspring_ids"] = offspring_ids_;
  return j;
}

GeneticAlgorithm GeneticAlgorithm::from_json(const nlohmann::json& j) {
  const auto& format = at(j, "format");
  if (!format.is_string() || format.get<std::string>() != "privflock.ga/1")
    bad("format", "must be \"privflock.ga/1\"");

  const auto& c = at(j, "config");
  GaConfig cfg;
  auto get_int = [&](const char* key) {
    const auto& v = at(c, key);
    if (!v.is_number_integer()) bad(std::string("config.") + key, "must be an integer");
    return v.get<int>();
  };
  auto get_double = [&](const char* key) {
    const auto& v = at(c, key);
    if (!v.is_number()) bad(std::string("config.") + key, "must be a number");
    return v.get<double>();
  };
  auto get_string = [&](const char* key) {
    const auto& v = at(c, key);
    if (!v.is_string()) bad(std::string("config.") + key, "must be a string");
    return v.get<std::string>();
  };
  cfg.population = get_int("population");
  cfg.generations = get_int("generations");
  cfg.selection_param = get_int("selection_param");
  cfg.crossover_probability = get_double("crossover_probability");
  cfg.eta_c = get_double("eta_c");
  cfg.mutation_probability = get_double("mutation_probability");
  cfg.eta_m = get_double("eta_m");
  const std::string sel = get_string("selection");
  if (sel == "truncated") cfg.selection = Selection::truncated;
  else if (sel == "tournament") cfg.selection = Selection::tournament;
  else bad("config.selection", "must be \"truncated\" or \"tournament\", got \"" + sel + "\"");
  const std::string cx = get_string("crossover");
  if (cx == "single") cfg.crossover = Crossover::single_point;
  else if (cx == "sbx") cfg.crossover = Crossover::sbx;
  else bad("config.crossover", "must be \"single\" or \"sbx\", got \"" + cx + "\"");
  const std::string mu = get_string("mutation");
  if (mu == "uniform") cfg.mutation = Mutation::uniform;
  else if (mu == "polynomial") cfg.mutation = Mutation::polynomial;
  else bad("config.mutation", "must be \"uniform\" or \"polynomial\", got \"" + mu + "\"");
  const auto& rescore = at(c, "rescore_parents");
  if (!rescore.is_boolean()) bad("config.rescore_parents", "must be a boolean");
  cfg.rescore_parents = rescore.get<bool>();
  validate_config(cfg);

  GeneticAlgorithm ga;
  ga.config_ = cfg;
  ga.lower_ = doubles_from_json(at(j, "lower"), "lower");
  ga.upper_ = doubles_from_json(at(j, "upper"), "upper");
  validate_bounds(ga.lower_, ga.upper_);

  const auto& r = at(j, "rng");
  const auto& words = at(r, "words");
  if (!words.is_array() || words.size() != 4) bad("rng.words", "must hold 4 hex strings");
  Rng::State st{};
  for (int i = 0; i < 4; ++i) st.words[i] = parse_hex64(words[static_cast<std::size_t>(i)], "rng.words");
  const auto& has_spare = at(r, "has_spare");
  if (!has_spare.is_boolean()) bad("rng.has_spare", "must be a boolean");
  st.has_spare = has_spare.get<bool>();
  st.spare = std::bit_cast<double>(parse_hex64(at(r, "spare_bits"), "rng.spare_bits"));
  ga.rng_.set_state(st);

  const auto& gen = at(j, "generation");
  if (!gen.is_number_integer() || gen.get<long long>() < 0) bad("generation", "must be a non-negative integer");
  ga.generation_ = gen.get<int>();
  const auto& next_id = at(j, "next_id");
  if (!next_id.is_number_unsigned()) bad("next_id", "must be an unsigned integer");
  ga.next_id_ = next_id.get<std::uint64_t>();

  std::vector<Chromosome> pop = chromosomes_from_json(at(j, "population"), "population");
  const auto& sj = at(j, "scores");
  if (!sj.is_array()) bad("scores", "must be an array");
  std::vector<double> scores;
  for (const auto& s : sj) scores.push_back(score_from_json(s, "scores"));
  std::vector<std::uint64_t> ids = ids_from_json(at(j, "ids"), "ids");
  std::vector<Chromosome> kids = chromosomes_from_json(at(j, "offspring"), "offspring");
  std::vector<std::uint64_t> kid_ids = ids_from_json(at(j, "offspring_ids"), "offspring_ids");

  const auto m = static_cast<std::size_t>(cfg.population);
  const bool had_population = !pop.empty();
  if (had_population) {
    // Reuses set_population's checks, then restores the recorded ids.
    const std::uint64_t saved_next = ga.next_id_;
    ga.set_population(std::move(pop), std::move(scores));
    ga.next_id_ = saved_next;
    if (ids.size() != m) bad("ids", "must hold one id per individual");
    ga.ids_ = std::move(ids);
  } else if (!scores.empty() || !ids.empty()) {
    bad("scores", "must be empty without a population");
  }
  if (!kids.empty()) {
    if (!had_population) bad("offspring", "must be empty without a population");
    if (kids.size() != m || kid_ids.size() != m) bad("offspring", "must hold one chromosome and id per slot");
    for (const Chromosome& k : kids) {
      if (k.size() != ga.lower_.size()) bad("offspring", "chromosomes must match the bounds' length");
      for (std::size_t g = 0; g < k.size(); ++g)
        if (!(k[g] >= ga.lower_[g] && k[g] <= ga.upper_[g])) bad("offspring", "gene outside its bounds");
    }
    ga.offspring_ = std::move(kids);
    ga.offspring_ids_ = std::move(kid_ids);
  } else if (!kid_ids.empty()) {
    bad("offspring_ids", "must be empty without offspring");
  }
  return ga;
}

}  // namespace privflock
