// Discriminator speed, for the CNN (/cnn) and the set network (/set): one
// training epoch over 2,400 windows (N = 9, C = 11, batch 64, shuffling and
// dropout on; /set_shuffled also shuffles every window's robots), and
// eval-mode inference on one flight's 24 windows. Targets (cnn): epoch
// <= 150 ms, inference <= 300 µs; the set network no slower than the CNN.
// PyTorch side by side: tools/bench_torch_discriminator.py.
#include <benchmark/benchmark.h>

#include <memory>
#include <vector>

#include "common/rng.hpp"
#include "coordinator/adversary/trainer.hpp"

namespace {

using namespace privflock;

void random_windows(int count, std::vector<float>& x, std::vector<std::int32_t>& y) {
  Rng rng(1);
  x.resize(static_cast<std::size_t>(count) * 11 * 9 * 3);
  for (auto& v : x) v = static_cast<float>(rng.normal(0, 3));
  y.resize(count);
  for (auto& l : y) l = static_cast<std::int32_t>(rng.below(9));
}

// The reference network of `arch` with the default trainer settings.
std::unique_ptr<Discriminator> make(DiscriminatorArchitecture arch, bool shuffle_robots = false) {
  DiscriminatorConfig cfg;
  cfg.architecture = arch;
  TrainerOptions opt = TrainerOptions::from_config(cfg);
  opt.shuffle_robots = shuffle_robots;
  Rng init(1);
  return std::make_unique<Discriminator>(make_network(cfg, 9, init), opt, 1);
}

void BM_TrainEpoch2400(benchmark::State& state, DiscriminatorArchitecture arch, bool shuffle_robots) {
  std::vector<float> x;
  std::vector<std::int32_t> y;
  random_windows(2400, x, y);
  const auto owner = make(arch, shuffle_robots);
  Discriminator& d = *owner;
  d.train_epoch(x, y);  // warm-up: buffers reach their final size
  for (auto _ : state) {
    const auto st = d.train_epoch(x, y);
    benchmark::DoNotOptimize(st.mean_loss);
  }
  state.counters["windows/s"] = benchmark::Counter(2400.0 * state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK_CAPTURE(BM_TrainEpoch2400, cnn, DiscriminatorArchitecture::cnn, false)
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);
BENCHMARK_CAPTURE(BM_TrainEpoch2400, set, DiscriminatorArchitecture::set, false)
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);
BENCHMARK_CAPTURE(BM_TrainEpoch2400, set_shuffled, DiscriminatorArchitecture::set, true)
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);

void BM_InferFlight24(benchmark::State& state, DiscriminatorArchitecture arch) {
  std::vector<float> x;
  std::vector<std::int32_t> y;
  random_windows(24, x, y);
  const auto owner = make(arch);
  Discriminator& d = *owner;
  std::vector<float> logits;
  d.logits(x, logits);
  for (auto _ : state) {
    d.logits(x, logits);
    benchmark::DoNotOptimize(logits.data());
  }
}
BENCHMARK_CAPTURE(BM_InferFlight24, cnn, DiscriminatorArchitecture::cnn)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_InferFlight24, set, DiscriminatorArchitecture::set)->Unit(benchmark::kMicrosecond);

void BM_ScoreFlight24(benchmark::State& state, DiscriminatorArchitecture arch) {
  WindowSet w;
  w.samples = 11;
  w.robots = 9;
  random_windows(24, w.data, w.labels);
  const auto owner = make(arch);
  Discriminator& d = *owner;
  ObjectiveConfig obj;
  for (auto _ : state) {
    const auto s = d.score_flight(w, obj);
    benchmark::DoNotOptimize(s.privacy_loss);
  }
}
BENCHMARK_CAPTURE(BM_ScoreFlight24, cnn, DiscriminatorArchitecture::cnn)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_ScoreFlight24, set, DiscriminatorArchitecture::set)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
