// Discriminator speed: one training epoch over 2,400 windows (N = 9, C = 11,
// batch 64, shuffling and dropout on), and eval-mode inference on one
// flight's 24 windows. Targets: epoch <= 150 ms, inference <= 300 µs.
// PyTorch side by side: tools/bench_torch_discriminator.py.
#include <benchmark/benchmark.h>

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

void BM_TrainEpoch2400(benchmark::State& state) {
  std::vector<float> x;
  std::vector<std::int32_t> y;
  random_windows(2400, x, y);
  Discriminator d(nn::DiscriminatorShape{}, TrainerOptions{}, 1);
  d.train_epoch(x, y);  // warm-up: buffers reach their final size
  for (auto _ : state) {
    const auto st = d.train_epoch(x, y);
    benchmark::DoNotOptimize(st.mean_loss);
  }
  state.counters["windows/s"] = benchmark::Counter(2400.0 * state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_TrainEpoch2400)->Unit(benchmark::kMillisecond)->MinTime(2.0);

void BM_InferFlight24(benchmark::State& state) {
  std::vector<float> x;
  std::vector<std::int32_t> y;
  random_windows(24, x, y);
  Discriminator d(nn::DiscriminatorShape{}, TrainerOptions{}, 1);
  std::vector<float> logits;
  d.logits(x, logits);
  for (auto _ : state) {
    d.logits(x, logits);
    benchmark::DoNotOptimize(logits.data());
  }
}
BENCHMARK(BM_InferFlight24)->Unit(benchmark::kMicrosecond);

void BM_ScoreFlight24(benchmark::State& state) {
  WindowSet w;
  w.samples = 11;
  w.robots = 9;
  random_windows(24, w.data, w.labels);
  Discriminator d(nn::DiscriminatorShape{}, TrainerOptions{}, 1);
  ObjectiveConfig obj;
  for (auto _ : state) {
    const auto s = d.score_flight(w, obj);
    benchmark::DoNotOptimize(s.privacy_loss);
  }
}
BENCHMARK(BM_ScoreFlight24)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
