#include "tools/eval/champions.hpp"

#include <iostream>
#include <mutex>
#include <optional>

#include "coordinator/cluster/local_evaluator.hpp"
#include "tools/eval/observed_flights.hpp"
#include "tools/eval/parallel.hpp"
#include "tools/eval/report_text.hpp"
#include "tools/eval/run_source.hpp"
#include "tools/eval/verdicts.hpp"

namespace privflock::eval {

namespace {

using nlohmann::json;

// One controller at one noise level: the three adversaries' verdicts.
json observation_row(const RunSource& run, const Controller& c, const FlownController& f, double noise_variance,
                     const EvalOptions& o) {
  const Experiment& e = run.experiment;
  const int N = e.flight.robots;
  const std::vector<WindowSet> views = observe_flights(e, f, noise_variance, o);
  json row = {{"noise_variance", noise_variance}};
  row["final"] = verdict_json(judge(*load_discriminator(e, run.final_weights), views, e.objective), N);
  row["pretrained"] = run.pretrained_weights.empty()
                          ? json(nullptr)
                          : verdict_json(judge(*load_discriminator(e, run.pretrained_weights), views, e.objective), N);
  const RetrainOptions ro{o.train_fraction, retrain_epochs(o, e), retrain_seed(o, c.genes, noise_variance),
                          retrain_architecture(o, e), o.order};
  row["retrained"] = retrained_json(retrain_and_test(e, views, ro), N);
  return row;
}

json settings_json(const EvalOptions& o, const Experiment& e) {
  return {{"flights", o.flights},
          {"seed", o.seed},
          {"order", to_string(o.order)},
          {"leader", to_string(o.leader)},
          {"noise_variances", o.noise},
          {"retrain", {{"epochs", retrain_epochs(o, e)},
                       {"train_fraction", o.train_fraction},
                       {"split", "by flight"},
                       {"architecture", to_string(retrain_architecture(o, e))},
                       {"order", to_string(o.order)}}}};
}

// " Retrained: the set network, trained in shuffled order." (nothing for a
// report without these settings).
std::string retrained_text(const json& retrain) {
  if (!retrain.contains("architecture")) return "";
  return " Retrained: the " + retrain["architecture"].get<std::string>() + " network, trained in " +
         retrain["order"].get<std::string>() + " order.";
}

// The first controller with c's genes (c itself when none before it has them).
std::size_t first_with_genes(const RunSource& run, std::size_t c) {
  for (std::size_t d = 0; d < c; ++d)
    if (run.controllers[d].genes == run.controllers[c].genes) return d;
  return c;
}

// Every controller × noise level, on o.threads threads; rows[c][s]. A
// controller with an earlier one's genes has its flights, hence its rows.
std::vector<std::vector<json>> observation_rows(const RunSource& run, const std::vector<FlownController>& flown,
                                                const EvalOptions& o) {
  std::vector<std::size_t> jobs;  // c · levels + s, unique controllers only
  for (std::size_t c = 0; c < run.controllers.size(); ++c)
    if (first_with_genes(run, c) == c)
      for (std::size_t s = 0; s < o.noise.size(); ++s) jobs.push_back(c * o.noise.size() + s);
  std::vector<std::vector<json>> rows(run.controllers.size(), std::vector<json>(o.noise.size()));
  std::mutex progress;
  int done = 0;
  parallel_for(static_cast<int>(jobs.size()), o.threads, [&](int i) {
    const std::size_t c = jobs[static_cast<std::size_t>(i)] / o.noise.size(), s = jobs[static_cast<std::size_t>(i)] % o.noise.size();
    rows[c][s] = observation_row(run, run.controllers[c], flown[c], o.noise[s], o);
    std::lock_guard lock(progress);
    std::cerr << "flock-eval: judged and retrained " << ++done << "/" << jobs.size() << " (" << run.controllers[c].role
              << ", σ² = " << o.noise[s] << ")\n";
  });
  for (std::size_t c = 0; c < run.controllers.size(); ++c) rows[c] = rows[first_with_genes(run, c)];
  return rows;
}

}  // namespace

json evaluate_champions(const std::string& run_dir, const EvalOptions& o) {
  validate(o);
  const RunSource run = load_run(run_dir);
  const Experiment& e = run.experiment;
  load_discriminator(e, run.final_weights);  // refuse weights of another N or C before flying
  if (!run.pretrained_weights.empty()) load_discriminator(e, run.pretrained_weights);
  LocalEvaluator evaluator(o.threads);
  std::vector<FlownController> flown;
  std::uint64_t next_id = 0;
  for (const Controller& c : run.controllers) {
    flown.push_back(fly_controller(evaluator, e, c.genes, o, c.role, next_id));
    next_id += static_cast<std::uint64_t>(o.flights);
  }
  const auto rows = observation_rows(run, flown, o);
  json controllers = json::array();
  for (std::size_t c = 0; c < run.controllers.size(); ++c)
    controllers.push_back({{"role", run.controllers[c].role},
                           {"genes", run.controllers[c].genes},
                           {"recorded", run.controllers[c].recorded},
                           {"flocking", flocking_summary(flown[c].results, e.objective)},
                           {"observations", rows[c]}});
  return {{"command", "champions"},
          {"run", run_dir},
          {"experiment", e.name},
          {"trajectory", to_string(e.flight.trajectory)},
          {"champions_from", run.champions_from},
          {"robots", e.flight.robots},
          {"chance", 1.0 / e.flight.robots},
          {"discriminators", {{"final", run.final_weights},
                              {"pretrained", run.pretrained_weights.empty() ? json(nullptr) : json(run.pretrained_weights)}}},
          {"settings", settings_json(o, e)},
          {"controllers", controllers}};
}

std::string champions_markdown(const json& report) {
  std::string md = "## " + report["run"].get<std::string>() + " (" + report["trajectory"].get<std::string>() +
                   "), order " + report["settings"]["order"].get<std::string>() + ", leader " +
                   report["settings"]["leader"].get<std::string>() + "\n\n";
  md += "Accuracy % [95 % Wilson] over windows (flights); chance " + percent(report["chance"].get<double>()) + " %." +
        retrained_text(report["settings"]["retrain"]) + "\n\n";
  md += "| controller | F median [IQR] | crashed flights | σ² | final D | pretrained D | retrained (majority baseline) |\n";
  md += "|---|---|---|---|---|---|---|\n";
  for (const json& c : report["controllers"])
    for (const json& row : c["observations"]) {
      const json& fl = c["flocking"];
      md += "| " + c["role"].get<std::string>() + " | " + f_text(fl["F"]) + " | " +
            std::to_string(fl["crashed_flights"].get<int>()) + "/" + std::to_string(fl["flights"].get<int>()) +
            " | " + number_text(row["noise_variance"].get<double>()) + " | " + verdict_text(row["final"]) + " | " +
            verdict_text(row["pretrained"]) + " | " + verdict_text(row["retrained"]) +
            (row["retrained"].is_null() ? "" : " (" + percent(row["retrained"]["majority_baseline"]) + ")") + " |\n";
    }
  return md;
}

}  // namespace privflock::eval
