// flock-disc: the discriminator from the command line.
//
//   flock-disc info WEIGHTS
//   flock-disc predict WEIGHTS WINDOWS.npy
//   flock-disc train [--weights IN] --windows X.npy --labels Y.npy --epochs E
//                    [--batch B] [--lr LR] [--momentum M] [--weight-decay WD]
//                    [--grad-clip G] [--seed S] [--no-shuffle] [--no-dropout] --out OUT
//   flock-disc init --robots N --samples C [--seed S] --out OUT
//   flock-disc collect --experiment FILE --flights K [--hand-tuned]
//                      --out-windows X.npy --out-labels Y.npy
//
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

int cmd_info(const std::string& path) {
  const TensorFile f = decode_tensor_file(read_file_bytes(path), {'P', 'F', 'L', 'K', 'D', 'I', 'S', 'C'}, path);
  const auto net = load_weights(path);
  json tensors = json::array();
  for (const auto& t : f.tensors)
    tensors.push_back({{"name", t.name}, {"dtype", to_string(t.dtype)}, {"shape", t.shape}});
  const auto& s = net.shape();
  json out = {{"file", path},
              {"version", f.version},
              {"robots", s.robots},
              {"samples", s.samples},
              {"channels", s.channels},
              {"hidden", s.hidden},
              {"parameters", net.parameter_count()},
              {"num_batches_tracked", net.batchnorm().num_batches_tracked()},
              {"tensors", tensors}};
  std::cout << out.dump(2) << "\n";
  return 0;
}

int cmd_predict(const std::string& weights, const std::string& windows) {
  auto net = load_weights(weights);
  const auto x = read_npy_f32(windows);
  check_windows(x, windows);
  if (x.shape[1] != net.shape().samples || x.shape[2] != net.shape().robots)
    throw FileFormatError(windows + ": windows are C=" + std::to_string(x.shape[1]) + " N=" +
                          std::to_string(x.shape[2]) + " but the weights expect C=" +
                          std::to_string(net.shape().samples) + " N=" + std::to_string(net.shape().robots));
  Discriminator d(std::move(net), TrainerOptions{}, 0);
  std::vector<float> z;
  d.logits(x.data, z);
  const int N = d.network().shape().robots;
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

struct TrainArgs {
  std::string weights, windows, labels, out;
  int epochs = 1;
  int batch = 64;
  double lr = 0.025, momentum = 0.9, weight_decay = 3e-4, grad_clip = 5.0, dropout = 0.5;
  std::uint64_t seed = 1;
  bool no_shuffle = false, no_dropout = false;
};

int cmd_train(const TrainArgs& a) {
  const auto x = read_npy_f32(a.windows);
  check_windows(x, a.windows);
  const auto y = read_npy_i32(a.labels);
  if (y.shape.size() != 1 || y.shape[0] != x.shape[0])
    throw FileFormatError(a.labels + ": labels must have shape [" + std::to_string(x.shape[0]) + "], got " +
                          shape_string(y.shape));
  TrainerOptions opt;
  opt.sgd.learning_rate = a.lr;
  opt.sgd.momentum = a.momentum;
  opt.sgd.weight_decay = a.weight_decay;
  opt.sgd.grad_clip = a.grad_clip;
  opt.batch_size = a.batch;
  opt.shuffle = !a.no_shuffle;
  opt.dropout = !a.no_dropout;
  nn::DiscriminatorShape shape;
  shape.samples = static_cast<int>(x.shape[1]);
  shape.robots = static_cast<int>(x.shape[2]);
  shape.dropout = a.dropout;
  std::unique_ptr<Discriminator> d;
  if (a.weights.empty()) {
    d = std::make_unique<Discriminator>(shape, opt, a.seed);
  } else {
    auto net = load_weights(a.weights, a.dropout);
    if (net.shape().samples != shape.samples || net.shape().robots != shape.robots)
      throw FileFormatError(a.windows + ": windows are C=" + std::to_string(shape.samples) + " N=" +
                            std::to_string(shape.robots) + " but " + a.weights + " expects C=" +
                            std::to_string(net.shape().samples) + " N=" + std::to_string(net.shape().robots));
    d = std::make_unique<Discriminator>(std::move(net), opt, a.seed);
  }
  for (auto label : y.data)
    if (label < 0 || label >= shape.robots)
      throw FileFormatError(a.labels + ": label " + std::to_string(label) + " not in [0, " +
                            std::to_string(shape.robots) + ")");
  for (int e = 0; e < a.epochs; ++e) {
    const auto st = d->train_epoch(x.data, y.data);
    std::cout << json{{"epoch", e}, {"loss", st.mean_loss}, {"accuracy", st.accuracy}, {"windows", st.windows}}.dump()
              << std::endl;
  }
  save_weights(d->network(), a.out);
  return 0;
}

int cmd_init(int robots, int samples, std::uint64_t seed, const std::string& out) {
  nn::DiscriminatorShape shape;
  shape.robots = robots;
  shape.samples = samples;
  Discriminator d(shape, TrainerOptions{}, seed);  // the same initialisation as `train` without --weights
  save_weights(d.network(), out);
  std::cout << json{{"out", out}, {"robots", robots}, {"samples", samples}, {"parameters", d.network().parameter_count()}}.dump()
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

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"flock-disc: inspect, run, train and initialise privflock discriminator weights"};
  app.require_subcommand(1);

  std::string info_path;
  auto* info = app.add_subcommand("info", "Print a weights file's shapes and parameter count as JSON");
  info->add_option("WEIGHTS", info_path, "Weights file")->required();

  std::string pred_weights, pred_windows;
  auto* predict = app.add_subcommand("predict", "Print eval-mode logits of every window as JSON");
  predict->add_option("WEIGHTS", pred_weights, "Weights file")->required();
  predict->add_option("WINDOWS", pred_windows, "float32 .npy, shape [S, C, N, 3]")->required();

  TrainArgs ta;
  auto* train = app.add_subcommand("train", "Train on windows and labels; prints loss/accuracy per epoch");
  train->add_option("--weights", ta.weights, "Start from this weights file (default: fresh init from --seed)");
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
  train->add_option("--out", ta.out, "Output weights file")->required();

  int robots = 9, samples = 11;
  std::uint64_t init_seed = 1;
  std::string init_out;
  auto* init = app.add_subcommand("init", "Write freshly initialised weights (PyTorch defaults)");
  init->add_option("--robots", robots, "N")->required()->check(CLI::Range(2, 1000));
  init->add_option("--samples", samples, "C, samples per window")->required()->check(CLI::Range(1, 100000));
  init->add_option("--seed", init_seed, "Seed");
  init->add_option("--out", init_out, "Output weights file")->required();

  CollectArgs ca;
  auto* collect = app.add_subcommand("collect", "Simulate flights and write their windows and labels as .npy");
  collect->add_option("--experiment", ca.experiment, "Experiment JSON")->required();
  collect->add_option("--flights", ca.flights, "Number of flights")->required()->check(CLI::Range(1, 1000000));
  collect->add_flag("--hand-tuned", ca.hand_tuned, "Fly the paper's hand-tuned controller (random leader position)");
  collect->add_option("--out-windows", ca.out_windows, "Output windows .npy")->required();
  collect->add_option("--out-labels", ca.out_labels, "Output labels .npy")->required();
  collect->add_option("--threads", ca.threads, "Flights in parallel (default: one per core)")->check(CLI::Range(0, 4096));

  if (const int code = privflock::parse_command_line(app, argc, argv); code >= 0) return code;
  try {
    if (*info) return cmd_info(info_path);
    if (*predict) return cmd_predict(pred_weights, pred_windows);
    if (*train) return cmd_train(ta);
    if (*init) return cmd_init(robots, samples, init_seed, init_out);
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
