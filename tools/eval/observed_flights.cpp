#include "tools/eval/observed_flights.hpp"

#include <bit>

#include "common/rng.hpp"
#include "tools/eval/observer.hpp"

namespace privflock::eval {

namespace {
constexpr std::uint64_t kObserverTag = 0x0B5E'47E4;
constexpr std::uint64_t kRetrainTag = 0x4E74'A1;
}  // namespace

FlownController fly_controller(Evaluator& evaluator, const Experiment& e, const std::vector<double>& genes,
                               const EvalOptions& o, const std::string& label, std::uint64_t first_id) {
  FlownController f;
  f.tasks = controller_tasks(e, genes, o.flights, o.seed, o.leader, first_id);
  f.results = fly(evaluator, f.tasks, label);
  return f;
}

std::vector<WindowSet> observe_flights(const Experiment& e, const FlownController& f, double noise_variance,
                                       const EvalOptions& o) {
  const Observer observer{noise_variance, o.order, derive_seed(o.seed, {kObserverTag})};
  const int C = e.discriminator.samples_per_window();
  std::vector<WindowSet> views;
  for (std::size_t k = 0; k < f.results.size(); ++k) {
    if (f.results[k].status != FlightStatus::ok) {
      WindowSet none;
      none.samples = C;
      none.robots = e.flight.robots;
      views.push_back(std::move(none));
      continue;
    }
    views.push_back(observe(f.results[k], C, observer, f.tasks[k].spec.seed));
  }
  return views;
}

std::uint64_t retrain_seed(const EvalOptions& o, const std::vector<double>& genes, double noise_variance) {
  return derive_seed(o.seed, {kRetrainTag, genes_key(genes), std::bit_cast<std::uint64_t>(noise_variance),
                              static_cast<std::uint64_t>(o.order), static_cast<std::uint64_t>(o.leader)});
}

}  // namespace privflock::eval
