// What the run keeps of the GA population's flights: for every survivor its
// flight (to record, re-score or re-simulate it) and its observations (for
// `rescore_parents`), and the champions so far (min F and min Υ over every ok
// flight of generation 0 onwards).
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/objective.hpp"
#include "coordinator/cluster/evaluator.hpp"
#include "coordinator/run/flight_scoring.hpp"

namespace privflock {

// One flight of the run, as records and checkpoints carry it.
struct FlightRef {
  std::uint64_t task_id = 0;
  int generation = 0;
  int index = 0;
  std::uint64_t seed = 0;
  std::vector<double> genes;
  double flocking = kFailedLoss, privacy = 0, genetic = kFailedLoss;  // F, P, Υ

  // As generations.jsonl and summary.json show it (null for no value).
  nlohmann::json record() const;
  // Exact, for checkpoints.
  nlohmann::json checkpoint_json() const;
  // Inverse of checkpoint_json; throws std::runtime_error naming `what`.
  static FlightRef from_checkpoint(const nlohmann::json& j, const std::string& what);
};

// A survivor's observations (FlightResult's observation samples).
struct StoredObservations {
  int leader_id = 0;
  int robots = 0;
  int samples = 0;
  std::vector<float> xyz;  // (samples × robots × 3)
};

class PopulationBook {
 public:
  // Takes the champions' place if `r` (an ok flight) beats them.
  void consider_champion(const FlightRef& r);

  // After reinsertion: the population is now `survivors` (the GA's ids). A
  // survivor the book already holds keeps its entry; a newcomer is offspring i
  // with offspring_ids[i] == id, whose flight is offspring[i] and outcome
  // outcomes[i] (its observations are kept when the flight was ok).
  void replace_population(std::span<const std::uint64_t> survivors, std::span<const std::uint64_t> offspring_ids,
                          std::span<const FlightRef> offspring, std::span<const EvalOutcome> outcomes);

  // `rescore_parents`: P and Υ of the survivors `ids` judged again from their
  // stored observations by `judge`; F is unchanged. A survivor without
  // observations (a failed flight) keeps `scores[k]`. Returns the new Υ in
  // the order of `ids` and updates the book's entries.
  std::vector<double> rescore(std::span<const std::uint64_t> ids, std::span<const double> scores,
                              const std::function<FlightScore(const FlightResult&)>& judge,
                              const ObjectiveConfig& objective);

  const FlightRef& at(std::uint64_t id) const { return refs_.at(id); }
  const std::optional<FlightRef>& champion_flocking() const { return champion_flocking_; }  // min F
  const std::optional<FlightRef>& champion_genetic() const { return champion_genetic_; }    // min Υ

  // Checkpoint parts: the entries and champions as JSON, the observations as bytes.
  nlohmann::json checkpoint_json() const;
  std::string encode_observations() const;
  // Inverses; throw std::runtime_error (or FileFormatError) naming the fault.
  void restore(const nlohmann::json& j, const std::string& observations);

 private:
  std::map<std::uint64_t, FlightRef> refs_;                // by GA id
  std::map<std::uint64_t, StoredObservations> observations_;  // by GA id, ok flights only
  std::optional<FlightRef> champion_flocking_, champion_genetic_;
};

}  // namespace privflock
