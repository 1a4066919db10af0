// The whole discriminator: gradients, modes, initialisation, training,
// determinism and the allocation-free batch loop.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "coordinator/nn/cross_entropy.hpp"
#include "coordinator/nn/discriminator_net.hpp"
#include "coordinator/adversary/trainer.hpp"
#include "disc_test_util.hpp"

namespace privflock {
namespace {

using nn::DiscriminatorNet;
using nn::DiscriminatorShape;
using nn::Mode;

DiscriminatorShape small_shape() {
  DiscriminatorShape s;
  s.robots = 4;
  s.samples = 3;
  s.channels = 3;
  s.hidden = 7;
  s.dropout = 0.5;
  return s;
}

// Whole network (train mode, dropout on with a replayed mask): every parameter's
// gradient and the input gradient match finite differences of the mean cross-entropy.
TEST(DiscriminatorNetTest, GradientsMatchFiniteDifferences) {
  const auto shape = small_shape();
  DiscriminatorNet<double> net(shape);
  Rng init(11);
  net.init_default(init);
  Rng rng(12);
  for (auto* p : net.parameters())  // move BN off γ = 1, β = 0
    if (p->name.rfind("bn.", 0) == 0) p->value = test::random_vector(p->size(), rng, 0.5);
  const int B = 5;
  auto x = test::random_vector(static_cast<std::size_t>(B) * shape.input_size(), rng, 2.0);
  const std::vector<std::int32_t> labels{0, 3, 1, 2, 3};
  const Rng mask_rng(13);
  std::vector<double> dz(static_cast<std::size_t>(B) * shape.robots), dx(x.size());
  auto loss = [&] {
    Rng r = mask_rng;
    const double* z = net.forward(x.data(), B, Mode::train, &r);
    return nn::softmax_cross_entropy(z, labels.data(), shape.robots, B, dz.data()).mean_loss;
  };
  loss();
  net.backward(dz.data(), dx.data());
  std::vector<std::vector<double>> grads;
  for (auto* p : net.parameters()) grads.push_back(p->grad);
  const auto gx = test::check_gradient(x, dx, loss);
  EXPECT_LE(gx.max_excess, 0) << "input, max abs error " << gx.max_abs_error;
  int i = 0;
  for (auto* p : net.parameters()) {
    const auto g = test::check_gradient(p->value, grads[i++], loss);
    EXPECT_LE(g.max_excess, 0) << p->name << ", max abs error " << g.max_abs_error;
  }
}

// Parameter count of the reference configuration (N = 9, C = 11): ≈ 0.23 M.
TEST(DiscriminatorNetTest, ReferenceParameterCount) {
  DiscriminatorNet<float> net(DiscriminatorShape{});
  EXPECT_EQ(net.parameter_count(), 16 * 11 * 9 + 16 + 16 + 16 + 432 * 512 + 512 + 512 * 9 + 9);
  EXPECT_EQ(net.parameter_count(), 227945);
}

// PyTorch default init: weights within ±1/√fan_in (kaiming a=√5), biases within ±1/√fan_in,
// BatchNorm γ=1 β=0, running 0/1; same seed gives the same values.
TEST(DiscriminatorNetTest, DefaultInitialisationBoundsAndRepeatability) {
  DiscriminatorNet<float> a(DiscriminatorShape{}), b(DiscriminatorShape{});
  Rng ra(5), rb(5);
  a.init_default(ra);
  b.init_default(rb);
  const double fan[8] = {99, 99, 0, 0, 432, 432, 512, 512};
  for (int i = 0; i < 8; ++i) {
    const auto* p = a.parameters()[i];
    EXPECT_EQ(p->value, b.parameters()[i]->value) << p->name;
    if (fan[i] == 0) continue;
    const float bound = static_cast<float>(1.0 / std::sqrt(fan[i]));
    float lo = 1, hi = -1;
    for (float v : p->value) {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
    EXPECT_GE(lo, -bound * 1.000001f) << p->name;
    EXPECT_LE(hi, bound * 1.000001f) << p->name;
    if (p->size() > 1000) {
      EXPECT_GT(hi, bound * 0.99f) << p->name;
    }
  }
  for (float v : a.batchnorm().weight().value) EXPECT_EQ(v, 1.f);
  for (float v : a.batchnorm().running_var()) EXPECT_EQ(v, 1.f);
}

// Train mode (batch statistics) and eval mode (running statistics) give different
// logits; eval is repeatable, touches no statistics and ignores the dropout Rng.
TEST(DiscriminatorNetTest, EvalDiffersFromTrainAndIsDeterministic) {
  const auto shape = small_shape();
  DiscriminatorNet<float> net(shape);
  Rng init(21);
  net.init_default(init);
  Rng data(22);
  std::vector<float> x(static_cast<std::size_t>(6) * shape.input_size());
  for (auto& v : x) v = static_cast<float>(data.normal(0, 3));
  const int K = shape.robots * 6;
  const float* z = net.forward(x.data(), 6, Mode::eval);
  const std::vector<float> eval1(z, z + K);
  Rng drop(23);
  const Rng drop_before = drop;
  const auto rm = net.batchnorm().running_mean();
  z = net.forward(x.data(), 6, Mode::eval, &drop);
  EXPECT_EQ(std::vector<float>(z, z + K), eval1);
  EXPECT_TRUE(drop == drop_before);
  EXPECT_EQ(net.batchnorm().running_mean(), rm);
  z = net.forward(x.data(), 6, Mode::train, nullptr);
  const std::vector<float> train(z, z + K);
  double diff = 0;
  for (int i = 0; i < K; ++i) diff = std::max(diff, static_cast<double>(std::abs(train[i] - eval1[i])));
  EXPECT_GT(diff, 1e-3);
  EXPECT_NE(net.batchnorm().running_mean(), rm);
  EXPECT_EQ(net.batchnorm().num_batches_tracked(), 1);
}

// A separable task (the leader pulls ahead of the flock) reaches ≥ 95% held-out accuracy in a few epochs.
TEST(DiscriminatorTrainingTest, LearnsSeparableSyntheticTask) {
  Rng data(31);
  std::vector<float> xtr, xte;
  std::vector<std::int32_t> ytr, yte;
  test::synthetic_windows(1600, 9, 11, data, xtr, ytr);
  test::synthetic_windows(400, 9, 11, data, xte, yte);
  Discriminator d(DiscriminatorShape{}, TrainerOptions{}, 7);
  EpochStats st;
  for (int e = 0; e < 6; ++e) st = d.train_epoch(xtr, ytr);
  const auto ev = d.evaluate(xte, yte);
  EXPECT_GE(ev.accuracy, 0.95) << "train loss " << st.mean_loss << " acc " << st.accuracy;
  EXPECT_LT(ev.mean_cross_entropy, st.mean_loss + 0.5);
  EXPECT_GT(ev.mean_confidence, 0.8);
}

// Same seed and data → bit-identical weights, BN buffers and momentum after an epoch
// (shuffling and dropout on); a different seed → different weights.
TEST(DiscriminatorTrainingTest, SameSeedSameWeights) {
  Rng data(41);
  std::vector<float> x;
  std::vector<std::int32_t> y;
  test::synthetic_windows(200, 9, 11, data, x, y);
  Discriminator a(DiscriminatorShape{}, TrainerOptions{}, 3), b(DiscriminatorShape{}, TrainerOptions{}, 3),
      c(DiscriminatorShape{}, TrainerOptions{}, 4);
  const auto sa = a.train_epoch(x, y), sb = b.train_epoch(x, y);
  c.train_epoch(x, y);
  EXPECT_EQ(sa.mean_loss, sb.mean_loss);
  for (int i = 0; i < 8; ++i) {
    const auto& pa = a.network().parameters()[i]->value;
    const auto& pb = b.network().parameters()[i]->value;
    ASSERT_EQ(pa.size(), pb.size());
    EXPECT_EQ(std::memcmp(pa.data(), pb.data(), pa.size() * sizeof(float)), 0) << i;
    const auto& ma = a.optimizer().momentum_buffers()[i];
    const auto& mb = b.optimizer().momentum_buffers()[i];
    EXPECT_EQ(std::memcmp(ma.data(), mb.data(), ma.size() * sizeof(float)), 0) << i;
  }
  EXPECT_EQ(a.network().batchnorm().running_var(), b.network().batchnorm().running_var());
  EXPECT_NE(a.network().parameters()[4]->value, c.network().parameters()[4]->value);
}

// Flight score: P = 1 / (mean CE + γ) from eval-mode windows; a flight without windows scores chance (log N).
TEST(DiscriminatorTrainingTest, ScoreFlightUsesPrivacyLoss) {
  Discriminator d(DiscriminatorShape{}, TrainerOptions{}, 9);
  Rng data(51);
  WindowSet w;
  w.samples = 11;
  w.robots = 9;
  test::synthetic_windows(24, 9, 11, data, w.data, w.labels);
  ObjectiveConfig obj;
  const auto s = d.score_flight(w, obj);
  const auto ev = d.evaluate(w.data, w.labels);
  EXPECT_EQ(s.windows, 24);
  EXPECT_DOUBLE_EQ(s.mean_cross_entropy, ev.mean_cross_entropy);
  EXPECT_NEAR(s.privacy_loss, 1.0 / (ev.mean_cross_entropy + obj.gamma), 1e-12);
  WindowSet empty;
  empty.samples = 11;
  empty.robots = 9;
  EXPECT_NEAR(d.score_flight(empty, obj).mean_cross_entropy, std::log(9.0), 1e-12);
}

// Bad inputs to the trainer are std::invalid_argument naming the sizes.
TEST(DiscriminatorTrainingTest, RejectsMismatchedInputs) {
  Discriminator d(small_shape(), TrainerOptions{}, 1);
  std::vector<float> x(36 * 2 + 1);
  std::vector<std::int32_t> y(2);
  EXPECT_THROW(d.train_epoch(x, y), std::invalid_argument);
  x.resize(72);
  y.resize(3);
  EXPECT_THROW(d.train_epoch(x, y), std::invalid_argument);
}

}  // namespace
}  // namespace privflock
