#include "tools/eval/matrix.hpp"

#include <iostream>
#include <mutex>

#include "coordinator/cluster/local_evaluator.hpp"
#include "tools/eval/observed_flights.hpp"
#include "tools/eval/parallel.hpp"
#include "tools/eval/report_text.hpp"
#include "tools/eval/run_source.hpp"
#include "tools/eval/verdicts.hpp"

namespace privflock::eval {

namespace {

using nlohmann::json;

struct NamedWeights {
  std::string name, path;
};

// A label per run: its trajectory, or its position when trajectories repeat.
std::vector<std::string> run_labels(const std::vector<RunSource>& runs) {
  std::vector<std::string> labels;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    std::string l = to_string(runs[i].experiment.flight.trajectory);
    for (std::size_t j = 0; j < runs.size(); ++j)
      if (j != i && runs[j].experiment.flight.trajectory == runs[i].experiment.flight.trajectory)
        l += "#" + std::to_string(i + 1);
    labels.push_back(l);
  }
  return labels;
}

// D_pre (when the first run kept pretrained.bin), then D_<label> per run;
// each must fit every run's experiment.
std::vector<NamedWeights> matrix_discriminators(const std::vector<RunSource>& runs,
                                                const std::vector<std::string>& labels) {
  std::vector<NamedWeights> d;
  if (!runs[0].pretrained_weights.empty()) d.push_back({"D_pre", runs[0].pretrained_weights});
  for (std::size_t i = 0; i < runs.size(); ++i) d.push_back({"D_" + labels[i], runs[i].final_weights});
  for (const auto& w : d)
    for (const auto& r : runs) load_discriminator(r.experiment, w.path);
  return d;
}

// Column c at one noise level: every discriminator's verdict.
json matrix_column(const RunSource& run, const FlownController& f, const std::vector<NamedWeights>& discs,
                   double noise_variance, const EvalOptions& o) {
  const Experiment& e = run.experiment;
  const std::vector<WindowSet> views = observe_flights(e, f, noise_variance, o);
  json column = json::array();
  for (const auto& d : discs)
    column.push_back(verdict_json(judge(*load_discriminator(e, d.path), views, e.objective), e.flight.robots));
  return column;
}

json noise_tables(const std::vector<RunSource>& runs, const std::vector<FlownController>& flown,
                  const std::vector<NamedWeights>& discs, const EvalOptions& o) {
  const int columns = static_cast<int>(runs.size());
  std::vector<json> cols(runs.size() * o.noise.size());
  std::mutex progress;
  int done = 0;
  parallel_for(static_cast<int>(cols.size()), o.threads, [&](int i) {
    const auto s = static_cast<std::size_t>(i / columns), c = static_cast<std::size_t>(i % columns);
    cols[static_cast<std::size_t>(i)] = matrix_column(runs[c], flown[c], discs, o.noise[s], o);
    std::lock_guard lock(progress);
    std::cerr << "flock-eval: judged " << ++done << "/" << cols.size() << " columns\n";
  });
  json tables = json::array();
  for (std::size_t s = 0; s < o.noise.size(); ++s) {
    json cells = json::array();  // cells[row][column]
    for (std::size_t r = 0; r < discs.size(); ++r) {
      json row = json::array();
      for (std::size_t c = 0; c < runs.size(); ++c) row.push_back(cols[s * runs.size() + c][r]);
      cells.push_back(row);
    }
    tables.push_back({{"noise_variance", o.noise[s]}, {"cells", cells}});
  }
  return tables;
}

}  // namespace

json evaluate_matrix(const std::vector<std::string>& run_dirs, const EvalOptions& o) {
  validate(o);
  if (run_dirs.empty()) throw InputError("matrix: no run directories");
  std::vector<RunSource> runs;
  for (const auto& d : run_dirs) runs.push_back(load_run(d));
  const auto labels = run_labels(runs);
  const auto discs = matrix_discriminators(runs, labels);
  LocalEvaluator evaluator(o.threads);
  std::vector<FlownController> flown;
  json columns = json::array(), rows = json::array();
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const Controller& c = controller(runs[i], "min_Y");
    flown.push_back(fly_controller(evaluator, runs[i].experiment, c.genes, o, labels[i] + " min_Y",
                                   static_cast<std::uint64_t>(i * o.flights)));
    columns.push_back({{"name", labels[i]}, {"run", runs[i].dir}, {"controller", "min_Y"}, {"genes", c.genes},
                       {"recorded", c.recorded}, {"flocking", flocking_summary(flown[i].results, runs[i].experiment.objective)}});
  }
  for (const auto& d : discs) rows.push_back({{"name", d.name}, {"weights", d.path}});
  const int N = runs[0].experiment.flight.robots;
  return {{"command", "matrix"},
          {"robots", N},
          {"chance", 1.0 / N},
          {"settings", {{"flights", o.flights}, {"seed", o.seed}, {"order", to_string(o.order)},
                        {"leader", to_string(o.leader)}, {"noise_variances", o.noise}}},
          {"discriminators", rows},
          {"flight_sets", columns},
          {"tables", noise_tables(runs, flown, discs, o)}};
}

std::string matrix_markdown(const json& report) {
  std::string md;
  const json& cols = report["flight_sets"];
  for (const json& t : report["tables"]) {
    md += "### σ² = " + number_text(t["noise_variance"].get<double>()) + " m², order " +
          report["settings"]["order"].get<std::string>() + ", " + std::to_string(report["settings"]["flights"].get<int>()) +
          " flights per champion; accuracy % [95 % Wilson] n=windows (flights), chance " +
          percent(report["chance"].get<double>()) + " %\n\n| discriminator |";
    for (const json& c : cols) md += " " + c["name"].get<std::string>() + " min-Υ |";
    md += "\n|---|";
    for (std::size_t c = 0; c < cols.size(); ++c) md += "---|";
    md += "\n";
    for (std::size_t r = 0; r < report["discriminators"].size(); ++r) {
      md += "| " + report["discriminators"][r]["name"].get<std::string>() + " |";
      for (const json& cell : t["cells"][r]) md += " " + verdict_text(cell) + " |";
      md += "\n";
    }
    md += "\n";
  }
  return md;
}

}  // namespace privflock::eval
