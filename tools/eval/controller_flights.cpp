#include "tools/eval/controller_flights.hpp"

#include <algorithm>
#include <string_view>
#include <cmath>
#include <iostream>
#include <map>
#include <stdexcept>

#include <unistd.h>

#include "common/atomic_file.hpp"
#include "common/chromosome.hpp"
#include "common/objective.hpp"
#include "common/rng.hpp"
#include "tools/eval/stats.hpp"

namespace privflock::eval {

namespace {
constexpr std::uint64_t kFlightTag = 0xF10C'E7A1;
constexpr std::uint64_t kLeaderTag = 0xF10C'1EAD;
}  // namespace

std::uint64_t genes_key(std::span<const double> genes) {
  return fnv1a64(std::string_view(reinterpret_cast<const char*>(genes.data()), genes.size_bytes()));
}

std::uint64_t flight_seed(std::uint64_t seed, std::span<const double> genes, int k) {
  return derive_seed(seed, {kFlightTag, genes_key(genes), static_cast<std::uint64_t>(k)});
}

std::vector<EvalTask> controller_tasks(const Experiment& e, std::span<const double> genes, int flights,
                                       std::uint64_t seed, LeaderChoice leader, std::uint64_t first_id) {
  std::vector<EvalTask> tasks;
  for (int k = 0; k < flights; ++k) {
    EvalTask t;
    t.task_id = first_id + static_cast<std::uint64_t>(k);
    t.index = k;
    t.spec.flight = e.flight;
    t.spec.genes = genes_from_vector(genes);
    t.spec.observation_hz = e.discriminator.rate_hz;
    t.spec.seed = flight_seed(seed, genes, k);
    if (leader == LeaderChoice::uniform) {
      Rng rng(derive_seed(seed, {kLeaderTag, genes_key(genes), static_cast<std::uint64_t>(k)}));
      t.spec.leader_id = static_cast<int>(rng.below(static_cast<std::uint64_t>(e.flight.robots)));
    }
    tasks.push_back(std::move(t));
  }
  return tasks;
}

std::vector<FlightResult> fly(Evaluator& evaluator, std::span<const EvalTask> tasks, const std::string& label) {
  const bool terminal = isatty(STDERR_FILENO) != 0;
  const auto outcomes = evaluator.evaluate(tasks, [&](const EvalOutcome&, std::size_t done, std::size_t total) {
    if (terminal)  // one line, redrawn
      std::cerr << "\rflock-eval: " << label << " " << done << "/" << total << " flights" << (done == total ? "\n" : "")
                << std::flush;
    else if (done == total)  // a log: one line per batch
      std::cerr << "flock-eval: " << label << " " << total << " flights flown\n";
  });
  std::vector<FlightResult> results;
  for (const auto& o : outcomes) results.push_back(o.result);
  return results;
}

nlohmann::json flocking_summary(std::span<const FlightResult> flights, const ObjectiveConfig& objective) {
  std::vector<double> f;
  int failed = 0, crashed = 0, crashed_robots = 0, leader_crashed = 0;
  std::map<int, int> leaders;
  for (const FlightResult& r : flights) {
    if (r.status != FlightStatus::ok) {
      ++failed;
      continue;
    }
    ++leaders[r.leader_id];
    const double loss = flocking_loss(r.stats, objective);
    if (std::isfinite(loss)) f.push_back(loss);
    crashed += r.stats.crashed_robots > 0;
    crashed_robots += r.stats.crashed_robots;
    leader_crashed += r.stats.leader_crashed;
  }
  nlohmann::json leader_counts = nlohmann::json::object();
  for (const auto& [id, n] : leaders) leader_counts[std::to_string(id)] = n;
  const double q25 = quantile(f, 0.25), q75 = quantile(f, 0.75);
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  return {{"flights", flights.size()},
          {"failed_flights", failed},
          {"F", {{"median", num(quantile(f, 0.5))}, {"q25", num(q25)}, {"q75", num(q75)}, {"iqr", num(q75 - q25)},
                 {"flights", f.size()}, {"below_kappa", std::count_if(f.begin(), f.end(), [&](double x) { return x < objective.kappa; })}}},
          {"crashed_flights", crashed},
          {"crashed_robots", crashed_robots},
          {"leader_crashed_flights", leader_crashed},
          {"leaders", leader_counts}};
}

}  // namespace privflock::eval
