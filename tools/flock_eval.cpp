// flock-eval: re-fly a run's controllers on fresh seeds and measure how well
// adversaries name the leader (README "flock-eval").
//
//   flock-eval champions RUN_DIR [--flights K] [--out FILE.json] [--markdown FILE.md] [--threads T]
//                        [--seed S] [--order index|shuffled] [--noise S2[,S2...]] [--leader genes|uniform]
//                        [--epochs E] [--train-fraction F] [--architecture cnn|set]
//   flock-eval matrix RUN_DIR... [the same options but --architecture]
//
// JSON report on stdout (or --out); Markdown tables in --markdown, or on
// stdout when the JSON went to --out. Progress on stderr. Exit status: 0 ok;
// 1 a runtime failure; 2 bad command line or input (a run directory without
// champions, missing files, weights of another N or C, σ² < 0, K < 2).
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <charconv>
#include <exception>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "common/atomic_file.hpp"
#include "common/cli.hpp"
#include "common/config.hpp"
#include "tools/eval/champions.hpp"
#include "tools/eval/matrix.hpp"
#include "tools/eval/run_source.hpp"

namespace {

using nlohmann::json;
using namespace privflock;
using namespace privflock::eval;

struct CliOptions {
  std::vector<std::string> runs;
  std::string out, markdown, order = "index", leader = "genes", noise = "0", seed = "1", architecture;
  EvalOptions eval;
};

// "0,0.25,1" → {0, 0.25, 1}; InputError naming --noise for anything else.
std::vector<double> parse_noise(const std::string& text) {
  std::vector<double> levels;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    double v = 0;
    const auto [ptr, ec] = std::from_chars(item.data(), item.data() + item.size(), v);
    if (item.empty() || ec != std::errc() || ptr != item.data() + item.size())
      throw InputError("--noise: \"" + item + "\" is not a number (σ² list, e.g. 0,0.25,1,4)");
    levels.push_back(v);
  }
  return levels;
}

std::uint64_t parse_seed(const std::string& text) {
  std::uint64_t v = 0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (text.empty() || text[0] == '-' || text[0] == '+' || ec != std::errc() || ptr != text.data() + text.size())
    throw InputError("--seed must be an integer in [0, 18446744073709551615], got \"" + text + "\"");
  return v;
}

void add_common_options(CLI::App& cmd, CliOptions& o) {
  cmd.add_option("--flights", o.eval.flights, "K: fresh flights per controller (default 30, at least 2)");
  cmd.add_option("--out", o.out, "Write the JSON report here (default: stdout)");
  cmd.add_option("--markdown", o.markdown, "Write the Markdown tables here (default: stdout when --out is given)");
  cmd.add_option("--threads", o.eval.threads, "Flights, judging and retraining in parallel (default: one per core)");
  cmd.add_option("--seed", o.seed, "Seed of every fresh flight, noise draw, robot order, split and retraining (default 1)");
  cmd.add_option("--order", o.order,
                 "Robot order the observer sees: index (the paper: robots in index order) or shuffled (a random "
                 "order per window, the label moving with the leader)");
  cmd.add_option("--noise", o.noise,
                 "Observation noise: comma-separated variances σ² (m²) of Gaussian noise on x, y, z of the observed "
                 "positions, each its own rows (default 0; the paper: 0.25,1,4)");
  cmd.add_option("--leader", o.leader,
                 "Who leads the fresh flights: genes (the robot the controller's genes pick, as in the run) or "
                 "uniform (a random robot per flight, as pretraining draws it)");
  cmd.add_option("--epochs", o.eval.epochs, "Retrained adversary's epochs (default: the experiment's pretrain.epochs)");
  cmd.add_option("--train-fraction", o.eval.train_fraction,
                 "Retrained adversary: share of the flights it trains on; the others test it (default 0.7)");
}

void add_retrain_options(CLI::App& cmd, CliOptions& o) {
  cmd.add_option("--architecture", o.architecture,
                 "Retrained adversary's network: cnn (the paper's) or set (permutation-equivariant); default: the "
                 "experiment's discriminator.architecture. It trains on the order --order gives (shuffled: a fresh "
                 "random order per window each epoch)");
}

// The value `flag` names; InputError naming the flag and its choices otherwise.
template <NamedEnum E>
E parse_choice(const std::string& flag, const std::string& name) {
  try {
    return from_string<E>(name, flag);
  } catch (const ConfigError& e) {
    throw InputError(e.what());
  }
}

void finish_options(CliOptions& o) {
  o.eval.order = parse_choice<ObservationOrder>("--order", o.order);
  o.eval.leader = parse_choice<LeaderChoice>("--leader", o.leader);
  if (!o.architecture.empty())
    o.eval.architecture = parse_choice<DiscriminatorArchitecture>("--architecture", o.architecture);
  o.eval.noise = parse_noise(o.noise);
  o.eval.seed = parse_seed(o.seed);
  validate(o.eval);
  if (!o.out.empty()) check_output_path(o.out);
  if (!o.markdown.empty()) check_output_path(o.markdown);
}

void write_outputs(const CliOptions& o, const json& report, const std::string& markdown) {
  const std::string text = report.dump(2) + "\n";
  if (o.out.empty()) std::cout << text;
  else write_file_atomic(o.out, text);
  if (!o.markdown.empty()) write_file_atomic(o.markdown, markdown);
  else if (!o.out.empty()) std::cout << markdown;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"flock-eval: re-fly a run's controllers on fresh seeds and measure how well adversaries name the leader"};
  app.require_subcommand(1);
  CliOptions co, mo;
  auto* champions = app.add_subcommand(
      "champions", "The run's min-F champion, min-Υ champion and final best: F, crashes, and the leader-identification "
                   "accuracy of its final, pretrained and a retrained discriminator");
  champions->add_option("RUN_DIR", co.runs, "Run directory (flock-coordinator --out)")->required()->expected(1);
  add_common_options(*champions, co);
  add_retrain_options(*champions, co);
  auto* matrix = app.add_subcommand(
      "matrix", "Generalisation: D_pre (first run's pretrained) and each run's final discriminator against fresh "
                "flights of each run's min-Υ champion");
  matrix->add_option("RUN_DIRS", mo.runs, "Run directories, e.g. of line, sine and chevron")->required();
  add_common_options(*matrix, mo);

  if (const int code = parse_command_line(app, argc, argv); code >= 0) return code;
  try {
    CliOptions& o = *champions ? co : mo;
    finish_options(o);
    if (*champions) {
      const json report = evaluate_champions(o.runs[0], o.eval);
      write_outputs(o, report, champions_markdown(report));
    } else {
      const json report = evaluate_matrix(o.runs, o.eval);
      write_outputs(o, report, matrix_markdown(report));
    }
    return 0;
  } catch (const InputError& e) {
    std::cerr << "flock-eval: " << e.what() << "\n";
    return 2;
  } catch (const ConfigError& e) {
    std::cerr << "flock-eval: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "flock-eval: " << e.what() << "\n";
    return 1;
  }
}
