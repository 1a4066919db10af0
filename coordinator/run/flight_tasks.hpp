// The flights a run asks for: every task's spec and seed, derived from the
// experiment alone (docs/design.md "Determinism"). Each random stream of a run
// has its own seed path derive_seed(run seed, {tag, ...}).
#pragma once

#include <cstdint>
#include <vector>

#include "common/chromosome.hpp"
#include "common/config.hpp"
#include "coordinator/cluster/evaluator.hpp"
#include "coordinator/ga/ga.hpp"  // Chromosome

namespace privflock {

// Seed-path tags of a run's random streams.
namespace seed_tag {
inline constexpr std::uint64_t pretrain_flight = 1;  // {tag, i}: pretraining flight i
inline constexpr std::uint64_t pretrain_leader = 2;  // {tag, i}: its leader position
inline constexpr std::uint64_t pretrain_split = 3;   // {tag}: the held-out split
inline constexpr std::uint64_t evolve_flight = 4;    // {tag, generation, index}
inline constexpr std::uint64_t ga = 5;               // {tag}: the genetic algorithm
inline constexpr std::uint64_t adversary = 6;        // {tag}: initial weights, shuffles, dropout
inline constexpr std::uint64_t pretrain_draw = 7;    // {tag, i}: flight i's controller and trajectory shape
inline constexpr std::uint64_t pretrain_windows = 8; // {tag, i}: flight i's training-window starts
}  // namespace seed_tag

// The spec of one flight of `genes` with `seed` on trajectory `trajectory`.
// `bounded`: genes are checked against the schema (evolved chromosomes);
// pretraining's hand-tuned genes are not.
FlightSpec flight_spec(const Experiment& e, const std::vector<double>& genes, std::uint64_t seed,
                       TrajectoryKind trajectory, bool bounded);

// Pretraining's flights (pretrain.flights of them, trajectories cycling
// through pretrain.trajectories): the hand-tuned controller with every gene
// in pretrain.controller and every trajectory-shape value in
// pretrain.trajectory_shape drawn uniformly per flight, the leader as
// pretrain.leader says. Numbered from `next_task_id`, which advances past
// them. Generation 0, index i.
std::vector<EvalTask> pretrain_tasks(const Experiment& e, std::uint64_t& next_task_id);

// One generation's flights of chromosomes `xs` on flight.trajectory.
std::vector<EvalTask> generation_tasks(const Experiment& e, const std::vector<Chromosome>& xs, int generation,
                                       std::uint64_t& next_task_id);

// Pretraining's split of `flights` flights into held-out and training ones:
// a seeded shuffle; the first test_count positions of `order` are held out.
struct PretrainSplit {
  std::vector<std::size_t> order;  // flight indices, shuffled
  std::size_t test_count = 0;      // round(test_fraction × flights)
  std::vector<bool> held_out;      // by flight index
};
PretrainSplit pretrain_split(const Experiment& e, std::size_t flights);

}  // namespace privflock
