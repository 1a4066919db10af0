// The shapes of the run's records (docs/design.md "Run directory"): a line of
// flights.jsonl per flight, a line of generations.jsonl per generation, the
// pretraining report and summary.json. Records are for people and scripts:
// numbers without a value are null.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/chromosome.hpp"
#include "common/config.hpp"
#include "coordinator/adversary/trainer.hpp"
#include "coordinator/cluster/evaluator.hpp"
#include "coordinator/ga/ga.hpp"  // Chromosome
#include "coordinator/run/flight_scoring.hpp"
#include "coordinator/run/population_book.hpp"
#include "coordinator/run/run_status.hpp"

namespace privflock {

// One flights.jsonl line: ids, phase, seed, trajectory, genes, status (and
// error), leader, worker, attempts, wall time, metrics m and extras (ok
// flights), F, P, Υ and the adversary's verdict (ok flights).
nlohmann::json flight_record(const EvalTask& t, const EvalOutcome& o, RunPhase phase, const ScoredFlight& s,
                             const ObjectiveConfig& objective);
// A pretraining flight's line: as above with "held_out" and without P, Υ and
// the adversary (pretraining flights are not judged).
nlohmann::json pretrain_flight_record(const EvalTask& t, const EvalOutcome& o, const ScoredFlight& s, bool held_out,
                                      const ObjectiveConfig& objective);

// What a generations.jsonl line reports.
struct GenerationRecord {
  int generation = 0;
  std::span<const std::uint64_t> offspring_ids;  // GA ids of this generation's chromosomes
  std::span<const EvalTask> tasks;               // their flights, in the same order
  std::span<const Chromosome> genes;
  std::span<const ScoredFlight> scores;
  std::span<const std::uint64_t> population_ids;  // after reinsertion
  std::span<const double> population_scores;      // the GA's Υ of each
  std::size_t best = 0;                           // index into population_ids
  const PopulationBook* book = nullptr;
  EpochStats epoch;                               // this generation's discriminator epoch
  int archived_flights = 0;
  std::uint64_t flights_done = 0;
  std::uint64_t flights_failed = 0;
};
nlohmann::json generation_record(const GenerationRecord& g);

// A champion as generations.jsonl and summary.json show it, or null.
nlohmann::json champion_record(const std::optional<FlightRef>& champion);

}  // namespace privflock
