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
// flights), F, P, Υ and the adversary's verdict (ok flights), and the
// pretrained discriminator's P and verdict where scored.
nlohmann::json flight_record(const EvalTask& t, const EvalOutcome& o, RunPhase phase, const ScoredFlight& s,
                             const ObjectiveConfig& objective);
// A pretraining flight's line: as above with "held_out" and without P, Υ and
// the adversary (pretraining flights are not judged).
nlohmann::json pretrain_flight_record(const EvalTask& t, const EvalOutcome& o, const ScoredFlight& s, bool held_out,
                                      const ObjectiveConfig& objective);

// The adversary's verdicts on flights it has not trained on. A generation's
// flights are judged before its epoch (docs/design.md "One generation, as
// data", steps 4 and 6), so their windows are held out; accuracy() weights
// every window alike.
struct HeldOutTally {
  std::int64_t correct = 0;  // windows in which the leader was named
  std::int64_t windows = 0;
  std::int64_t flights = 0;  // ok flights with at least one window

  double accuracy() const;  // correct / windows; NaN without windows
  HeldOutTally& operator+=(const HeldOutTally& other);
};
// The tally of the ok flights among `scores`.
HeldOutTally held_out_tally(std::span<const ScoredFlight> scores);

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
  HeldOutTally held_out;                          // this generation's flights, judged before its epoch
  std::span<const int> archive_labels;            // the archive's windows per leader (N entries), after this generation's additions
  std::uint64_t flights_done = 0;
  std::uint64_t flights_failed = 0;
};
nlohmann::json generation_record(const GenerationRecord& g);

// summary.json's "discriminator": the last epoch's loss and accuracy, the last
// generation's held-out accuracy, the held-out accuracy of generations 1..G
// (`evolved`, windows pooled) and chance (1/N).
nlohmann::json discriminator_summary(const EpochStats& last_epoch, const HeldOutTally& last_held_out,
                                     const HeldOutTally& evolved, int robots);

// A champion as generations.jsonl and summary.json show it, or null.
nlohmann::json champion_record(const std::optional<FlightRef>& champion);

}  // namespace privflock
