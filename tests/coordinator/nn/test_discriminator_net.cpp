// The whole network: gradients, modes, initialisation, parameter count.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "coordinator/nn/cross_entropy.hpp"
#include "coordinator/nn/discriminator_net.hpp"
#include "coordinator/adversary/trainer.hpp"
#include "tests/coordinator/disc_test_util.hpp"
#include "tests/coordinator/nn/network_grad_check.hpp"

namespace privflock {
namespace {

using test::small_shape;

using nn::DiscriminatorNet;
using nn::DiscriminatorShape;
using nn::Mode;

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
  test::expect_gradients_match_finite_differences(net, x, B, labels, shape.robots);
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

}  // namespace
}  // namespace privflock
