// A controller's fresh flights and what an observer makes of them: the piece
// flock-eval's champions and matrix commands share.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/config.hpp"
#include "common/flight.hpp"
#include "coordinator/adversary/windows.hpp"
#include "coordinator/cluster/evaluator.hpp"
#include "tools/eval/eval_options.hpp"

namespace privflock::eval {

struct FlownController {
  std::vector<EvalTask> tasks;        // K, in flight order
  std::vector<FlightResult> results;  // the same order
};

// K flights (o.flights) of `genes` under `e`, on `evaluator`.
FlownController fly_controller(Evaluator& evaluator, const Experiment& e, const std::vector<double>& genes,
                               const EvalOptions& o, const std::string& label, std::uint64_t first_id);

// The windows an observer with σ² = `noise_variance` and o.order sees of each
// flight (one WindowSet per flight; none for a failed flight). Seeded from
// o.seed and each flight's seed.
std::vector<WindowSet> observe_flights(const Experiment& e, const FlownController& f, double noise_variance,
                                       const EvalOptions& o);

// The retrained adversary's seed for a controller at one noise level.
std::uint64_t retrain_seed(const EvalOptions& o, const std::vector<double>& genes, double noise_variance);

}  // namespace privflock::eval
