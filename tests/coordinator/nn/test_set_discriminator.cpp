// The permutation-equivariant network: gradients, equivariance, modes,
// initialisation, parameter count.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <numeric>
#include <vector>

#include "coordinator/nn/cross_entropy.hpp"
#include "coordinator/nn/set_discriminator.hpp"
#include "tests/coordinator/disc_test_util.hpp"
#include "tests/coordinator/nn/network_grad_check.hpp"

namespace privflock {
namespace {

using nn::Mode;
using nn::SetDiscriminatorNet;
using nn::SetDiscriminatorShape;

SetDiscriminatorShape small_set_shape() {
  SetDiscriminatorShape s;
  s.robots = 4;
  s.samples = 3;
  s.hidden = 5;
  s.dropout = 0.5;
  return s;
}

// Window b's robots reordered: new slot i holds old robot perm[b][i].
template <class T>
std::vector<T> permute_robots(const std::vector<T>& x, int batch, int samples, int robots,
                              const std::vector<std::vector<int>>& perm) {
  std::vector<T> out(x.size());
  for (int b = 0; b < batch; ++b)
    for (int c = 0; c < samples; ++c)
      for (int i = 0; i < robots; ++i)
        for (int a = 0; a < 3; ++a) {
          const std::size_t frame = (static_cast<std::size_t>(b) * samples + c) * robots;
          out[(frame + i) * 3 + a] = x[(frame + perm[b][i]) * 3 + a];
        }
  return out;
}

std::vector<std::vector<int>> random_perms(int batch, int robots, Rng& rng) {
  std::vector<std::vector<int>> perms(batch, std::vector<int>(robots));
  for (auto& p : perms) {
    std::iota(p.begin(), p.end(), 0);
    for (int i = robots - 1; i > 0; --i) std::swap(p[i], p[rng.below(static_cast<std::uint64_t>(i) + 1)]);
  }
  return perms;
}

// Whole network (train mode, dropout on with a replayed mask): every parameter's
// gradient and the input gradient match finite differences of the mean cross-entropy.
TEST(SetDiscriminatorTest, GradientsMatchFiniteDifferences) {
  const auto shape = small_set_shape();
  SetDiscriminatorNet<double> net(shape);
  Rng init(11);
  net.init_default(init);
  Rng rng(12);
  const int B = 5;
  auto x = test::random_vector(static_cast<std::size_t>(B) * shape.input_size(), rng, 2.0);
  const std::vector<std::int32_t> labels{0, 3, 1, 2, 3};
  test::expect_gradients_match_finite_differences(net, x, B, labels, shape.robots);
}

// Skipping the input gradient (dx = null) leaves every parameter gradient as it is with it.
TEST(SetDiscriminatorTest, BackwardWithoutInputGradientSetsTheSameParameterGradients) {
  const auto shape = small_set_shape();
  SetDiscriminatorNet<double> net(shape);
  Rng init(3);
  net.init_default(init);
  Rng rng(4);
  const int B = 3;
  const auto x = test::random_vector(static_cast<std::size_t>(B) * shape.input_size(), rng, 2.0);
  const auto g = test::random_vector(static_cast<std::size_t>(B) * shape.robots, rng);
  net.forward(x.data(), B, Mode::eval);
  std::vector<double> dx(x.size());
  net.backward(g.data(), dx.data());
  std::vector<std::vector<double>> with;
  for (auto* p : net.parameters()) with.push_back(p->grad);
  net.forward(x.data(), B, Mode::eval);
  net.backward(g.data(), nullptr);
  int i = 0;
  for (auto* p : net.parameters()) EXPECT_EQ(p->grad, with[i++]) << p->name;
}

// Permuting each window's robots permutes its logits the same way, bit for bit
// (eval mode), for float and double, at batch sizes that put a robot's column
// at every position of the Linear kernels' tiles.
template <class T>
void expect_equivariant(const SetDiscriminatorShape& shape, int batch, std::uint64_t seed) {
  SetDiscriminatorNet<T> net(shape);
  Rng init(seed);
  net.init_default(init);
  Rng rng(seed + 1);
  std::vector<T> x(static_cast<std::size_t>(batch) * shape.input_size());
  for (auto& v : x) v = static_cast<T>(rng.normal(0, 4));
  const T* z = net.forward(x.data(), batch, Mode::eval);
  const std::vector<T> logits(z, z + static_cast<std::size_t>(batch) * shape.robots);
  for (int trial = 0; trial < 5; ++trial) {
    const auto perms = random_perms(batch, shape.robots, rng);
    const auto xp = permute_robots(x, batch, shape.samples, shape.robots, perms);
    const T* zp = net.forward(xp.data(), batch, Mode::eval);
    for (int b = 0; b < batch; ++b)
      for (int i = 0; i < shape.robots; ++i) {
        const T want = logits[static_cast<std::size_t>(b) * shape.robots + perms[b][i]];
        const T got = zp[static_cast<std::size_t>(b) * shape.robots + i];
        EXPECT_EQ(std::memcmp(&want, &got, sizeof(T)), 0)
            << "window " << b << " slot " << i << ": " << got << " vs " << want << " (batch " << batch << ", " << sizeof(T) * 8 << "-bit)";
      }
  }
}

TEST(SetDiscriminatorTest, PermutingRobotsPermutesLogitsBitForBit) {
  const SetDiscriminatorShape reference{};
  for (int batch : {1, 2, 7, 64}) {
    expect_equivariant<float>(reference, batch, 31);
    expect_equivariant<double>(reference, batch, 32);
  }
  SetDiscriminatorShape odd = small_set_shape();
  odd.robots = 5;
  odd.hidden = 9;
  for (int batch : {1, 3, 8}) {
    expect_equivariant<float>(odd, batch, 33);
    expect_equivariant<double>(odd, batch, 34);
  }
}

// Parameter count of the reference configuration (N = 9, C = 11, H = 64).
TEST(SetDiscriminatorTest, ReferenceParameterCount) {
  SetDiscriminatorNet<float> net(SetDiscriminatorShape{});
  EXPECT_EQ(net.parameter_count(), (66 * 64 + 64) + (64 * 64 + 64) + (128 * 64 + 64) + (64 + 1));
  EXPECT_EQ(net.parameter_count(), 16769);
  EXPECT_EQ(net.input_size(), 11 * 9 * 3);
}

// PyTorch default init: every weight and bias within ±1/√fan_in, reaching near
// the bound; the same seed gives the same values, another seed others.
TEST(SetDiscriminatorTest, DefaultInitialisationBoundsAndRepeatability) {
  SetDiscriminatorNet<float> a(SetDiscriminatorShape{}), b(SetDiscriminatorShape{}), c(SetDiscriminatorShape{});
  Rng ra(5), rb(5), rc(6);
  a.init_default(ra);
  b.init_default(rb);
  c.init_default(rc);
  const double fan[8] = {66, 66, 64, 64, 128, 128, 64, 64};
  for (int i = 0; i < 8; ++i) {
    const auto* p = a.parameters()[i];
    EXPECT_EQ(p->value, b.parameters()[i]->value) << p->name;
    EXPECT_NE(p->value, c.parameters()[i]->value) << p->name;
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
}

// Train mode with dropout differs from eval; eval is repeatable and ignores the
// dropout Rng; train mode without an Rng equals eval (no batch statistics).
TEST(SetDiscriminatorTest, DropoutOnlyInTrainingAndEvalIsDeterministic) {
  const auto shape = small_set_shape();
  SetDiscriminatorNet<float> net(shape);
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
  z = net.forward(x.data(), 6, Mode::eval, &drop);
  EXPECT_EQ(std::vector<float>(z, z + K), eval1);
  EXPECT_TRUE(drop == drop_before);
  z = net.forward(x.data(), 6, Mode::train, nullptr);
  EXPECT_EQ(std::vector<float>(z, z + K), eval1);
  z = net.forward(x.data(), 6, Mode::train, &drop);
  double diff = 0;
  for (int i = 0; i < K; ++i) diff = std::max(diff, static_cast<double>(std::abs(z[i] - eval1[i])));
  EXPECT_GT(diff, 1e-4);
}

// Sizes below 1 and dropout outside [0, 1) are refused.
TEST(SetDiscriminatorTest, RejectsBadShapes) {
  auto s = small_set_shape();
  s.hidden = 0;
  EXPECT_THROW(SetDiscriminatorNet<float>{s}, std::invalid_argument);
  s = small_set_shape();
  s.dropout = 1.0;
  EXPECT_THROW(SetDiscriminatorNet<float>{s}, std::invalid_argument);
}

}  // namespace
}  // namespace privflock
