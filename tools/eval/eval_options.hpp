// flock-eval's settings shared by its commands (README "flock-eval").
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "common/config.hpp"
#include "tools/eval/controller_flights.hpp"
#include "tools/eval/observer.hpp"

namespace privflock::eval {

struct EvalOptions {
  int flights = 30;                     // K fresh flights per controller, >= 2
  int threads = 0;                      // flights and jobs in parallel; <= 0: one per core
  std::uint64_t seed = 1;               // every flight seed, noise, order, split and retraining
  ObservationOrder order = ObservationOrder::index;
  std::vector<double> noise{0.0};       // σ² levels (m²), each >= 0
  LeaderChoice leader = LeaderChoice::genes;
  int epochs = -1;                      // retrained adversary; < 0: the experiment's pretrain.epochs
  double train_fraction = 0.7;          // retrained adversary's training flights
  std::optional<DiscriminatorArchitecture> architecture;  // retrained adversary; none: the experiment's
};

// Throws InputError naming the option: K < 2, a negative or non-finite σ², no
// σ², a train fraction outside (0, 1).
void validate(const EvalOptions& o);

// The retrained adversary's epochs for experiment `e`.
int retrain_epochs(const EvalOptions& o, const Experiment& e);
// The retrained adversary's network for experiment `e`.
DiscriminatorArchitecture retrain_architecture(const EvalOptions& o, const Experiment& e);

}  // namespace privflock::eval
