// flock-disc: the discriminator from the command line.
//
//   flock-disc info WEIGHTS
//   flock-disc predict WEIGHTS WINDOWS.npy
//   flock-disc train [--weights IN | --architecture cnn|set] --windows X.npy
//                    --labels Y.npy --epochs E [--batch B] [--lr LR] [--momentum M]
//                    [--weight-decay WD] [--grad-clip G] [--seed S] [--no-shuffle]
//                    [--no-dropout] [--shuffle-robots] --out OUT
//   flock-disc init --robots N --samples C [--architecture cnn|set] [--seed S] --out OUT
//   flock-disc collect --experiment FILE --flights K [--hand-tuned]
//                      --out-windows X.npy --out-labels Y.npy
//
// Weights files of either architecture (cnn, the paper's; set, the
// permutation-equivariant network) are read by their magic; train and init
// make a fresh network of --architecture (default cnn).
// Windows are float32 .npy arrays (S × C × N × 3), labels int32 (S). Output is
// JSON on stdout (one object, or one line per epoch for train). Exit status:
// 0 ok; 1 a runtime failure (bad file, I/O); 2 a bad command line.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "common/cli.hpp"
#include "common/chromosome.hpp"
#include "common/config.hpp"
#include "common/objective.hpp"
#include "coordinator/cluster/local_evaluator.hpp"
#include "coordinator/files/npy.hpp"
#include "coordinator/adversary/trainer.hpp"
#include "coordinator/adversary/weights_file.hpp"
#include "coordinator/adversary/windows.hpp"
#include "worker/simulator.hpp"

namespace {

using nlohmann::json;
using namespace privflock;

// Shape of a (S × C × N × 3) windows array, and every value finite, validated.
void check_windows(const NpyArray<float>& x, const std::string& path) {
  if (x.shape.size() != 4 || x.shape[3] != 3)
    throw FileFormatError(path + ": windows must have shape [S, C, N, 3], got " + shape_string(x.shape));
  for (std::size_t i = 0; i < x.data.size(); ++i) {
    if (std::isfinite(x.data[i])) continue;
    const auto C = static_cast<std::size_t>(x.shape[1]), N = static_cast<std::size_t>(x.shape[2]);
    throw FileFormatError(path + ": value " + std::to_string(i) + " (window " + std::to_string(i / (C * N * 3)) +
                          ", sample " + std::to_string(i / (N * 3) % C) + ", robot " + std::to_string(i / 3 % N) +
                          ", axis " + std::to_string(i % 3) + ") is " + std::to_string(x.data[i]) +
                          "; windows must be finite");
  }
}

// A finite number in [lo, hi], or (lo, hi] when `lo_open` (CLI::Range and
// CLI::PositiveNumber let NaN and infinity through).
CLI::Validator finite_in(double lo, double hi, bool lo_open = false) {
  const std::string interval = std::string(lo_open ? "(" : "[") + json(lo).dump() + ", " + json(hi).dump() + "]";
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        const bool parsed = !text.empty() && end == text.c_str() + text.size();
        if (parsed && std::isfinite(v) && (lo_open ? v > lo : v >= lo) && v <= hi) return "";
        return "value " + text + " is not a finite number in " + interval;
      },
      "FLOAT in " + interval);
}

// `v` as JSON: a number, or null when it is not finite.
std::string json_number(float v) {
  if (!std::isfinite(v)) return "null";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*g", std::numeric_limits<float>::max_digits10, static_cast<double>(v));
  return buf;
}

// The architecture-specific part of `info`.
json shape_info(const nn::Network<float>& net) {
  if (net.architecture() == DiscriminatorArchitecture::set)
    return {{"hidden", static_cast<const nn::SetDiscriminatorNet<float>&>(net).shape().hidden}};
  const auto& cnn = static_cast<const nn::DiscriminatorNet<float>&>(net);
  return {{"channels", cnn.shape().channels},
          {"hidden", cnn.shape().hidden},
          {"num_batches_tracked", cnn.batchnorm().num_batches_tracked()}};
}

int cmd_info(const std::string& path) {
  const std::string bytes = read_file_bytes(path);
  const auto arch = weights_architecture(bytes, path);
  const TensorFile f = decode_tensor_file(
      bytes, arch == DiscriminatorArchitecture::set ? kSetWeightsMagic : kCnnWeightsMagic, path);
  const auto net = decode_any_weights(bytes, path);
  json tensors = json::array();
  for (const auto& t : f.tensors)
    tensors.push_back({{"name", t.name}, {"dtype", to_string(t.dtype)}, {"shape", t.shape}});
  json out = {{"file", path},
              {"architecture", to_string(arch)},
              {"version", f.version},
              {"robots", net->robots()},
              {"samples", net->samples()},
              {"parameters", net->parameter_count()}};
  out.update(shape_info(*net));
  out["tensors"] = tensors;
  std::cout << out.dump(2) << "\n";
  return 0;
}

// The windows' C and N must be the network's.
void check_fits(const NpyArray<float>& x, const std::string& windows, const nn::Network<float>& net,
                const std::string& weights) {
  if (x.shape[1] != net.samples() || x.shape[2] != net.robots())
    throw FileFormatError(windows + ": windows are C=" + std::to_string(x.shape[1]) + " N=" +
                          std::to_string(x.shape[2]) + " but " + weights + " expects C=" +
                          std::to_string(net.samples()) + " N=" + std::to_string(net.robots()));
}

int cmd_predict(const std::string& weights, const std::string& windows) {
  auto net = load_any_weights(weights);
  const auto x = read_npy_f32(windows);
  check_windows(x, windows);
  check_fits(x, windows, *net, weights);
  const int N = net->robots();
  Discriminator d(std::move(net), TrainerOptions{}, 0);
  std::vector<float> z;
  d.logits(x.data, z);
  const int S = static_cast<int>(x.shape[0]);
  // Hand-written so every float prints with max_digits10 (9) significant digits.
  std::string out = "{\"windows\": " + std::to_string(S) + ", \"robots\": " + std::to_string(N) + ", \"logits\": [";
  for (int i = 0; i < S; ++i) {
    out += i ? ",\n  [" : "\n  [";
    for (int k = 0; k < N; ++k) {
      if (k) out += ", ";
      out += json_number(z[static_cast<std::size_t>(i) * N + k]);
    }
    out += "]";
  }
  out += S ? "\n]}\n" : "]}\n";
  std::cout << out;
  return 0;
}

// A fresh discriminator of `architecture` with the default sizes, initialised
// from `seed` (the same as the coordinator's for that seed).
std::unique_ptr<Discriminator> fresh_discriminator(const std::string& architecture, int robots, int samples,
                                                   double dropout, const TrainerOptions& opt, std::uint64_t seed) {
  if (from_string<DiscriminatorArchitecture>(architecture, "--architecture") == DiscriminatorArchitecture::set) {
    nn::SetDiscriminatorShape shape;
    shape.robots = robots;
    shape.samples = samples;
    shape.dropout = dropout;
    return std::make_unique<Discriminator>(shape, opt, seed);
  }
  nn::DiscriminatorShape shape;
  shape.robots = robots;
  shape.samples = samples;
  shape.dropout = dropout;
  return std::make_unique<Discriminator>(shape, opt, seed);
}

struct TrainArgs {
  std::string weights, windows, labels, out, architecture;  // architecture "" = cnn, or the file's
  int epochs = 1;
  int batch = 64;
  double lr = 0.025, momentum = 0.9, weight_decay = 3e-4, grad_clip = 5.0, dropout = 0.5;
  std::uint64_t seed = 1;
  bool no_shuffle = false, no_dropout = false, shuffle_robots = false;
};

TrainerOptions trainer_options(const TrainArgs& a) {
  TrainerOptions opt;
  opt.sgd.learning_rate = a.lr;
  opt.sgd.momentum = a.momentum;
  opt.sgd.weight_decay = a.weight_decay;
  opt.sgd.grad_clip = a.grad_clip;
  opt.batch_size = a.batch;
  opt.shuffle = !a.no_shuffle;
  opt.dropout = !a.no_dropout;
  opt.shuffle_robots = a.shuffle_robots;
  return opt;
}

// The discriminator `train` starts from: --weights (whose architecture must
// be --architecture's, if given), else a fresh one.
std::unique_ptr<Discriminator> starting_discriminator(const TrainArgs& a, const NpyArray<float>& x) {
  const TrainerOptions opt = trainer_options(a);
  const int samples = static_cast<int>(x.shape[1]), robots = static_cast<int>(x.shape[2]);
  if (a.weights.empty())
    return fresh_discriminator(a.architecture.empty() ? "cnn" : a.architecture, robots, samples, a.dropout, opt,
                               a.seed);
  auto net = load_any_weights(a.weights, a.dropout);
  if (!a.architecture.empty() &&
      net->architecture() != from_string<DiscriminatorArchitecture>(a.architecture, "--architecture"))
    throw ConfigError("--architecture " + a.architecture + " but " + a.weights + " holds the " +
                      to_string(net->architecture()) + " network");
  check_fits(x, a.windows, *net, a.weights);
  return std::make_unique<Discriminator>(std::move(net), opt, a.seed);
}

int cmd_train(const TrainArgs& a) {
  const auto x = read_npy_f32(a.windows);
  check_windows(x, a.windows);
  const auto y = read_npy_i32(a.labels);
  if (y.shape.size() != 1 || y.shape[0] != x.shape[0])
    throw FileFormatError(a.labels + ": labels must have shape [" + std::to_string(x.shape[0]) + "], got " +
                          shape_string(y.shape));
  const auto d = starting_discriminator(a, x);
  const int robots = d->model().robots();
  for (auto label : y.data)
    if (label < 0 || label >= robots)
      throw FileFormatError(a.labels + ": label " + std::to_string(label) + " not in [0, " + std::to_string(robots) +
                            ")");
  for (int e = 0; e < a.epochs; ++e) {
    const auto st = d->train_epoch(x.data, y.data);
    std::cout << json{{"epoch", e}, {"loss", st.mean_loss}, {"accuracy", st.accuracy}, {"windows", st.windows}}.dump()
              << std::endl;
  }
  save_weights(d->model(), a.out);
  return 0;
}

struct InitArgs {
  int robots = 9, samples = 11;
  std::uint64_t seed = 1;
  std::string architecture = "cnn", out;
};

int cmd_init(const InitArgs& a) {
  // The same initialisation as `train` without --weights.
  const auto d = fresh_discriminator(a.architecture, a.robots, a.samples, 0.5, TrainerOptions{}, a.seed);
  save_weights(d->model(), a.out);
  std::cout << json{{"out", a.out},
                    {"architecture", a.architecture},
                    {"robots", a.robots},
                    {"samples", a.samples},
                    {"parameters", d->model().parameter_count()}}
                   .dump()
            << "\n";
  return 0;
}

struct CollectArgs {
  std::string experiment, out_windows, out_labels;
  int flights = 1;
  bool hand_tuned = false;
  int threads = 0;  // 0 = one per core
};

// Flights for a discriminator data set: flight k flies trajectory
// pretrain.trajectories[k mod n] with seed derive_seed(experiment seed, {collect tag, k});
// --hand-tuned uses the paper's controller with a random leader position,
// otherwise every gene is uniform within the GA's bounds.
int cmd_collect(const CollectArgs& a) {
  const Experiment e = load_experiment(a.experiment);
  const int C = e.discriminator.samples_per_window();
  constexpr std::uint64_t kCollectTag = 0xC011EC7;
  WindowSet all;
  all.samples = C;
  all.robots = e.flight.robots;
  std::vector<EvalTask> tasks;
  for (int k = 0; k < a.flights; ++k) {
    Rng rng(derive_seed(e.seed, {kCollectTag, static_cast<std::uint64_t>(k), 1}));
    EvalTask t;
    t.task_id = static_cast<std::uint64_t>(k);
    t.index = k;
    FlightSpec& spec = t.spec;
    spec.flight = e.flight;
    spec.flight.trajectory = e.pretrain.trajectories[k % e.pretrain.trajectories.size()];
    if (a.hand_tuned) {
      const double lx = rng.uniform(-1, 1), ly = rng.uniform(-1, 1);
      spec.genes = hand_tuned_genes(lx, ly);
    } else {
      std::vector<double> g;
      for (const auto& info : kGeneSchema) g.push_back(rng.uniform(info.lower, info.upper));
      spec.genes = genes_from_vector(g);
    }
    spec.observation_hz = e.discriminator.rate_hz;
    spec.seed = derive_seed(e.seed, {kCollectTag, static_cast<std::uint64_t>(k)});
    tasks.push_back(std::move(t));
  }
  // All cores; the windows are then gathered in flight order, so the output
  // does not depend on the thread count.
  LocalEvaluator evaluator(a.threads);
  const auto outcomes = evaluator.evaluate(tasks, [](const EvalOutcome& o, std::size_t done, std::size_t total) {
    std::cerr << "\rcollect: " << done << "/" << total << " flights" << (done == total ? "\n" : "") << std::flush;
    (void)o;
  });
  for (std::size_t k = 0; k < tasks.size(); ++k) {
    const FlightResult& r = outcomes[k].result;
    const auto w = make_windows(r, C);
    all.data.insert(all.data.end(), w.data.begin(), w.data.end());
    all.labels.insert(all.labels.end(), w.labels.begin(), w.labels.end());
    json line = {{"flight", k},
                 {"status", r.status == FlightStatus::ok ? "ok" : "error"},
                 {"trajectory", to_string(tasks[k].spec.flight.trajectory)},
                 {"leader", r.leader_id},
                 {"windows", w.count()}};
    if (r.status == FlightStatus::ok) {
      line["F"] = flocking_loss(r.stats, e.objective);
    } else {
      line["error"] = r.error;
    }
    std::cerr << line.dump() << std::endl;
  }
  write_npy(a.out_windows, {all.count(), C, all.robots, 3}, all.data);
  write_npy(a.out_labels, {all.count()}, all.labels);
  std::cout << json{{"flights", a.flights}, {"windows", all.count()}, {"samples", C}, {"robots", all.robots}}.dump()
            << "\n";
  return 0;
}

void add_train(CLI::App& app, TrainArgs& ta, CLI::App*& train) {
  train = app.add_subcommand("train", "Train on windows and labels; prints loss/accuracy per epoch");
  train->add_option("--weights", ta.weights, "Start from this weights file (default: fresh init from --seed)");
  train->add_option("--architecture", ta.architecture, "Network of a fresh start: cnn (default) or set")
      ->check(CLI::IsMember({"cnn", "set"}));
  train->add_option("--windows", ta.windows, "float32 .npy, shape [S, C, N, 3]")->required();
  train->add_option("--labels", ta.labels, "int32 .npy, shape [S], leader ids")->required();
  train->add_option("--epochs", ta.epochs, "Epochs")->required()->check(CLI::Range(0, 1000000));
  train->add_option("--batch", ta.batch, "Batch size")->check(CLI::Range(1, 100000));
  // The ranges of the experiment file's discriminator section (docs/experiment-file.md).
  train->add_option("--lr", ta.lr, "Learning rate")->check(finite_in(0.0, 10.0, true));
  train->add_option("--momentum", ta.momentum, "SGD momentum")->check(finite_in(0.0, 0.999999));
  train->add_option("--weight-decay", ta.weight_decay, "Weight decay")->check(finite_in(0.0, 1.0));
  train->add_option("--grad-clip", ta.grad_clip, "Global gradient-norm clip")->check(finite_in(0.0, 1e6, true));
  train->add_option("--dropout", ta.dropout, "Dropout probability")->check(finite_in(0.0, 0.999999));
  train->add_option("--seed", ta.seed, "Seed for initialisation, shuffling and dropout");
  train->add_flag("--no-shuffle", ta.no_shuffle, "Keep the windows in file order");
  train->add_flag("--no-dropout", ta.no_dropout, "Disable dropout");
  train->add_flag("--shuffle-robots", ta.shuffle_robots,
                  "Every window's robots in a fresh random order each epoch, labels following");
  train->add_option("--out", ta.out, "Output weights file")->required();
}

void add_init(CLI::App& app, InitArgs& ia, CLI::App*& init) {
  init = app.add_subcommand("init", "Write freshly initialised weights (PyTorch defaults)");
  init->add_option("--robots", ia.robots, "N")->required()->check(CLI::Range(2, 1000));
  init->add_option("--samples", ia.samples, "C, samples per window")->required()->check(CLI::Range(1, 100000));
  init->add_option("--architecture", ia.architecture, "cnn (default) or set")->check(CLI::IsMember({"cnn", "set"}));
  init->add_option("--seed", ia.seed, "Seed");
  init->add_option("--out", ia.out, "Output weights file")->required();
}

void add_collect(CLI::App& app, CollectArgs& ca, CLI::App*& collect) {
  collect = app.add_subcommand("collect", "Simulate flights and write their windows and labels as .npy");
  collect->add_option("--experiment", ca.experiment, "Experiment JSON")->required();
  collect->add_option("--flights", ca.flights, "Number of flights")->required()->check(CLI::Range(1, 1000000));
  collect->add_flag("--hand-tuned", ca.hand_tuned, "Fly the paper's hand-tuned controller (random leader position)");
  collect->add_option("--out-windows", ca.out_windows, "Output windows .npy")->required();
  collect->add_option("--out-labels", ca.out_labels, "Output labels .npy")->required();
  collect->add_option("--threads", ca.threads, "Flights in parallel (default: one per core)")->check(CLI::Range(0, 4096));
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"flock-disc: inspect, run, train and initialise privflock discriminator weights"};
  app.require_subcommand(1);

  std::string info_path;
  auto* info = app.add_subcommand("info", "Print a weights file's architecture, shapes and parameter count as JSON");
  info->add_option("WEIGHTS", info_path, "Weights file")->required();

  std::string pred_weights, pred_windows;
  auto* predict = app.add_subcommand("predict", "Print eval-mode logits of every window as JSON");
  predict->add_option("WEIGHTS", pred_weights, "Weights file (either architecture)")->required();
  predict->add_option("WINDOWS", pred_windows, "float32 .npy, shape [S, C, N, 3]")->required();

  TrainArgs ta;
  InitArgs ia;
  CollectArgs ca;
  CLI::App *train = nullptr, *init = nullptr, *collect = nullptr;
  add_train(app, ta, train);
  add_init(app, ia, init);
  add_collect(app, ca, collect);

  if (const int code = privflock::parse_command_line(app, argc, argv); code >= 0) return code;
  try {
    if (*info) return cmd_info(info_path);
    if (*predict) return cmd_predict(pred_weights, pred_windows);
    if (*train) return cmd_train(ta);
    if (*init) return cmd_init(ia);
    if (*collect) return cmd_collect(ca);
  } catch (const ConfigError& e) {
    std::cerr << "flock-disc: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "flock-disc: " << e.what() << "\n";
    return 1;
  }
  return 2;
}
