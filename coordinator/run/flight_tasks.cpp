#include "coordinator/run/flight_tasks.hpp"

#include <cmath>
#include <utility>

#include "common/rng.hpp"

namespace privflock {

FlightSpec flight_spec(const Experiment& e, const std::vector<double>& genes, std::uint64_t seed,
                       TrajectoryKind trajectory, bool bounded) {
  FlightSpec spec;
  spec.flight = e.flight;
  spec.flight.trajectory = trajectory;
  spec.genes = bounded ? genes_from_vector(genes) : genes_from_vector_unbounded(genes);
  spec.observation_hz = e.discriminator.rate_hz;
  spec.seed = seed;
  return spec;
}

namespace {

// The genes pretrain.controller ranges over, in its order.
struct GeneRange {
  std::vector<double> PretrainController::*range;
  double Genes::*gene;
};
constexpr GeneRange kPretrainGenes[] = {
    {&PretrainController::spread, &Genes::spread},
    {&PretrainController::omega, &Genes::omega},
    {&PretrainController::leader_sep_weight, &Genes::leader_sep_weight},
    {&PretrainController::leader_ali_weight, &Genes::leader_ali_weight},
    {&PretrainController::leader_coh_weight, &Genes::leader_coh_weight},
    {&PretrainController::leader_sep_cutoff_m, &Genes::leader_sep_cutoff_m},
    {&PretrainController::leader_ali_radius_m, &Genes::leader_ali_radius_m},
    {&PretrainController::leader_coh_radius_m, &Genes::leader_coh_radius_m},
    {&PretrainController::sep_weight, &Genes::sep_weight},
    {&PretrainController::ali_weight, &Genes::ali_weight},
    {&PretrainController::coh_weight, &Genes::coh_weight},
    {&PretrainController::sep_cutoff_m, &Genes::sep_cutoff_m},
    {&PretrainController::ali_radius_m, &Genes::ali_radius_m},
    {&PretrainController::coh_radius_m, &Genes::coh_radius_m},
};

struct ShapeRange {
  std::vector<double> PretrainShape::*range;
  double TrajectoryShape::*value;
};
constexpr ShapeRange kPretrainShape[] = {
    {&PretrainShape::sine_amplitude_m, &TrajectoryShape::sine_amplitude_m},
    {&PretrainShape::sine_period_ratio_m, &TrajectoryShape::sine_period_ratio_m},
    {&PretrainShape::chevron_period_m, &TrajectoryShape::chevron_period_m},
    {&PretrainShape::chevron_half_width_m, &TrajectoryShape::chevron_half_width_m},
};

double draw(const std::vector<double>& range, Rng& rng) { return rng.uniform(range[0], range[1]); }

}  // namespace

std::vector<EvalTask> pretrain_tasks(const Experiment& e, std::uint64_t& next_task_id) {
  const PretrainConfig& pc = e.pretrain;
  std::vector<EvalTask> tasks;
  for (int i = 0; i < pc.flights; ++i) {
    const auto n = static_cast<std::uint64_t>(i);
    Rng leader_rng(derive_seed(e.seed, {seed_tag::pretrain_leader, n}));
    const double lx = leader_rng.uniform(-1.0, 1.0);
    const double ly = leader_rng.uniform(-1.0, 1.0);
    const TrajectoryKind traj = pc.trajectories[static_cast<std::size_t>(i) % pc.trajectories.size()];
    Genes genes = hand_tuned_genes(lx, ly);
    Rng rng(derive_seed(e.seed, {seed_tag::pretrain_draw, n}));
    for (const GeneRange& g : kPretrainGenes) genes.*g.gene = draw(pc.controller.*g.range, rng);
    EvalTask t;
    t.task_id = next_task_id++;
    t.generation = 0;
    t.index = i;
    t.spec = flight_spec(e, to_vector(genes), derive_seed(e.seed, {seed_tag::pretrain_flight, n}), traj, false);
    for (const ShapeRange& r : kPretrainShape) t.spec.flight.trajectory_shape.*r.value = draw(pc.trajectory_shape.*r.range, rng);
    if (pc.leader == PretrainLeader::uniform)
      t.spec.leader_id = static_cast<int>(leader_rng.below(static_cast<std::uint64_t>(e.flight.robots)));
    tasks.push_back(std::move(t));
  }
  return tasks;
}

std::vector<EvalTask> generation_tasks(const Experiment& e, const std::vector<Chromosome>& xs, int generation,
                                       std::uint64_t& next_task_id) {
  std::vector<EvalTask> tasks;
  for (std::size_t i = 0; i < xs.size(); ++i) {
    EvalTask t;
    t.task_id = next_task_id++;
    t.generation = generation;
    t.index = static_cast<int>(i);
    const std::uint64_t seed =
        derive_seed(e.seed, {seed_tag::evolve_flight, static_cast<std::uint64_t>(generation), static_cast<std::uint64_t>(i)});
    t.spec = flight_spec(e, xs[i], seed, e.flight.trajectory, true);
    tasks.push_back(std::move(t));
  }
  return tasks;
}

PretrainSplit pretrain_split(const Experiment& e, std::size_t flights) {
  PretrainSplit s;
  s.order.resize(flights);
  for (std::size_t i = 0; i < flights; ++i) s.order[i] = i;
  Rng rng(derive_seed(e.seed, {seed_tag::pretrain_split}));
  for (std::size_t i = flights; i > 1; --i) std::swap(s.order[i - 1], s.order[rng.below(i)]);
  s.test_count = static_cast<std::size_t>(std::lround(e.pretrain.test_fraction * static_cast<double>(flights)));
  s.held_out.assign(flights, false);
  for (std::size_t k = 0; k < s.test_count; ++k) s.held_out[s.order[k]] = true;
  return s;
}

}  // namespace privflock
