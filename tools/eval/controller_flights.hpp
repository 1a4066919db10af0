// Fresh flights of one controller for flock-eval: their seeds, the tasks the
// in-process evaluator flies, and how well the controller flocked on them.
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/config.hpp"
#include "common/flight.hpp"
#include "coordinator/cluster/evaluator.hpp"

namespace privflock::eval {

// Which robot leads: the one the genes' leader position picks (as in the
// run), or a uniformly random robot per flight (as pretraining draws it).
// Named as the experiment file's enums are (to_string, from_string).
enum class LeaderChoice { genes, uniform };
inline constexpr EnumName<LeaderChoice> kLeaderChoiceNames[]{{LeaderChoice::genes, "genes"},
                                                             {LeaderChoice::uniform, "uniform"}};
constexpr std::span<const EnumName<LeaderChoice>> enum_names(LeaderChoice) { return kLeaderChoiceNames; }

// A 64-bit key of a chromosome (FNV-1a over the genes' bytes): equal
// genes, equal key, so a controller's flights do not depend on its role.
std::uint64_t genes_key(std::span<const double> genes);

// Flight k's seed: derive_seed(seed, {eval tag, genes_key, k}), a path no run uses.
std::uint64_t flight_seed(std::uint64_t seed, std::span<const double> genes, int k);

// K flights of `genes` on e's flight section and trajectory (task ids from
// `first_id`, index k, generation 0).
std::vector<EvalTask> controller_tasks(const Experiment& e, std::span<const double> genes, int flights,
                                       std::uint64_t seed, LeaderChoice leader, std::uint64_t first_id);

// Flies `tasks` on `evaluator`, showing "flock-eval: LABEL d/n flights" on
// stderr (redrawn on a terminal, one line at the end otherwise); results in
// task order.
std::vector<FlightResult> fly(Evaluator& evaluator, std::span<const EvalTask> tasks, const std::string& label);

// F (median, quartiles, IQR) over the ok flights with a finite F; failed,
// crashed flights (any robot crashed), crashed robots, flights whose leader
// crashed, and the leaders flown.
nlohmann::json flocking_summary(std::span<const FlightResult> flights, const ObjectiveConfig& objective);

}  // namespace privflock::eval
