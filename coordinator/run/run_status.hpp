// Where a run is (its phase) and a compact view of its state for whoever
// shows progress: the terminal line (progress_display.hpp) and the DDS
// run-progress topic (the app's publisher).
#pragma once

#include <cstdint>
#include <string_view>
#include <vector>

namespace privflock {

// A run's phases, in order. The names are the run's one vocabulary: the
// "phase" of a flight in flights.jsonl (pretrain, initial, evolve) and the
// phase a checkpoint resumes at.
enum class RunPhase {
  pretrain,  // hand-tuned flights, then the discriminator's pretraining epochs
  initial,   // generation 0: the random initial population
  evolve,    // generations 1 .. ga.generations
  finished,  // champions re-simulated, summary.json written
};

// "pretrain", "initial", "evolve", "finished".
const char* to_string(RunPhase phase);
// Inverse of to_string; throws std::runtime_error naming an unknown name.
RunPhase run_phase_from(std::string_view name);

struct ProgressSnapshot {
  RunPhase phase = RunPhase::pretrain;
  int generation = 0;             // current generation, 0 in pretraining and for the initial population
  int generations_total = 0;
  std::size_t batch_done = 0;     // flights finished in this batch
  std::size_t batch_total = 0;
  std::uint64_t flights_done = 0; // whole run so far
  std::uint64_t flights_total = 0;
  double best_flocking = 0;       // best F so far (NaN: none yet)
  double best_genetic = 0;        // best Υ so far (NaN: none yet)
  double accuracy = 0;            // discriminator training accuracy on its archive, last epoch (NaN: unknown)
  double held_out_accuracy = 0;   // the last generation's flights, judged before it trained on them (NaN: none yet)
  double eta_s = -1;              // < 0 unknown
};

struct RunStatus {
  ProgressSnapshot snapshot;
  double best_privacy = 0;          // P of the best-Υ individual
  double discriminator_loss = 0;
  double flights_per_s = 0;
  std::uint64_t flights_failed = 0;
  std::vector<double> best_flocking_history;  // per finished generation
  std::vector<double> best_genetic_history;
};

}  // namespace privflock
