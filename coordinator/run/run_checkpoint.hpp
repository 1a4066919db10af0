// The run's checkpoint (docs/design.md "Checkpoints"): after pretraining and
// after every generation, everything needed to continue exactly as if the run
// had not stopped, in one files/checkpoint_file.hpp container written
// atomically. Its state document (version 3) holds the run state below, the
// GA's state and the population book; its blobs the adversary's whole state
// and the survivors' observations. Reals are exact (common/json_codec.hpp).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/config.hpp"
#include "coordinator/adversary/adversary.hpp"
#include "coordinator/files/checkpoint_file.hpp"
#include "coordinator/ga/ga.hpp"
#include "coordinator/run/population_book.hpp"
#include "coordinator/run/run_directory.hpp"
#include "coordinator/run/run_records.hpp"
#include "coordinator/run/run_status.hpp"

namespace privflock {

// What the run checkpoints besides the GA, the adversary and the book.
struct RunState {
  RunPhase phase = RunPhase::pretrain;  // where a resume continues
  std::uint64_t next_task_id = 1;
  std::uint64_t flights_done = 0;
  std::uint64_t flights_failed = 0;
  nlohmann::json pretrain_report;                  // pretrain.json's content
  std::vector<double> best_flocking_history;       // champion F after each generation (NaN: none)
  std::vector<double> best_genetic_history;        // best Υ of the population after each generation
  EpochStats last_epoch;                           // the discriminator's latest epoch
  HeldOutTally last_held_out;                      // the latest generation's flights, judged before its epoch
  HeldOutTally held_out_evolved;                   // generations 1.. so far, summed (summary.json's mean)
  double flight_wall_sum_s = 0;                    // wall time of every flight; ETA and timings only
  double run_wall_s = 0;                           // wall time of the run before this process
};

// The parts a checkpoint is made of, borrowed.
struct RunCheckpointParts {
  const RunState& state;
  const GeneticAlgorithm& ga;
  const PopulationBook& book;
  const Adversary& adversary;
  const Adversary& pretrained;  // the discriminator as pretraining left it
};

// The checkpoint's bytes. `run_wall_s` replaces state.run_wall_s (the wall
// time so far); `logs` are the run directory's log sizes now.
std::string encode_run_checkpoint(const Experiment& e, const RunCheckpointParts& parts, double run_wall_s,
                                  const LogOffsets& logs);

// Throws std::runtime_error when `c` is of another version or was written by
// another experiment (naming both); reads nothing else.
void check_checkpoint_identity(const CheckpointFile& c, const Experiment& e);

// Restores every part from `c`. Throws std::runtime_error when the checkpoint
// is of another version or another experiment (naming both), or malformed.
void restore_run_checkpoint(const CheckpointFile& c, const Experiment& e, RunState& state, GeneticAlgorithm& ga,
                            PopulationBook& book, Adversary& adversary, Adversary& pretrained);

// The log sizes a checkpoint covers (a resume cuts the logs back to them).
// Throws std::runtime_error when the checkpoint lacks them.
LogOffsets checkpoint_log_offsets(const CheckpointFile& c);
// The phase a checkpoint resumes at.
RunPhase checkpoint_phase(const CheckpointFile& c);

// Identity of an experiment for checkpoints: FNV-1a of its resolved JSON.
std::string experiment_hash(const Experiment& e);

}  // namespace privflock
