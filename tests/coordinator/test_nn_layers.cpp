// Discriminator layers: gradients by finite differences (double build),
// BatchNorm statistics, max-pool ties, dropout modes.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "coordinator/nn/batchnorm2d.hpp"
#include "coordinator/nn/conv2d.hpp"
#include "coordinator/nn/cross_entropy.hpp"
#include "coordinator/nn/elementwise.hpp"
#include "coordinator/nn/linear.hpp"
#include "coordinator/nn/max_pool.hpp"
#include "disc_test_util.hpp"

namespace privflock::nn {
namespace {

using test::check_gradient;
using test::random_vector;

// L = Σ r ⊙ y for a fixed random r, so dL/dy = r.
double dot(const std::vector<double>& a, const double* b) {
  double s = 0;
  for (std::size_t i = 0; i < a.size(); ++i) s += a[i] * b[i];
  return s;
}

// Conv2d: weight, bias and input gradients match central differences.
TEST(Conv2dTest, GradientsMatchFiniteDifferences) {
  Rng rng(1);
  const int B = 2, Cin = 3, Cout = 4, H = 5, W = 3, P = H * W;
  Conv2d3x3<double> conv(Cin, Cout, H, W);
  conv.weight().value = random_vector(conv.weight().size(), rng);
  conv.bias().value = random_vector(conv.bias().size(), rng);
  auto x = random_vector(static_cast<std::size_t>(B) * Cin * P, rng);
  const auto r = random_vector(static_cast<std::size_t>(B) * P * Cout, rng);
  std::vector<double> y(r.size()), dx(x.size());
  auto loss = [&] {
    conv.forward(x.data(), B, y.data());
    return dot(r, y.data());
  };
  loss();
  conv.backward(r.data(), dx.data());
  const auto gw = conv.weight().grad, gb = conv.bias().grad;
  EXPECT_LE(check_gradient(x, dx, loss).max_excess, 0);
  EXPECT_LE(check_gradient(conv.weight().value, gw, loss).max_excess, 0);
  EXPECT_LE(check_gradient(conv.bias().value, gb, loss).max_excess, 0);
}

// Conv2d: output equals a direct 3×3 zero-padded convolution (PyTorch cross-correlation).
TEST(Conv2dTest, ForwardMatchesDirectConvolution) {
  Rng rng(2);
  const int B = 2, Cin = 2, Cout = 3, H = 4, W = 3, P = H * W;
  Conv2d3x3<double> conv(Cin, Cout, H, W);
  conv.weight().value = random_vector(conv.weight().size(), rng);
  conv.bias().value = random_vector(conv.bias().size(), rng);
  const auto x = random_vector(static_cast<std::size_t>(B) * Cin * P, rng);
  std::vector<double> y(static_cast<std::size_t>(B) * P * Cout);
  conv.forward(x.data(), B, y.data());
  for (int b = 0; b < B; ++b)
    for (int o = 0; o < Cout; ++o)
      for (int h = 0; h < H; ++h)
        for (int w = 0; w < W; ++w) {
          double s = conv.bias().value[o];
          for (int c = 0; c < Cin; ++c)
            for (int kh = 0; kh < 3; ++kh)
              for (int kw = 0; kw < 3; ++kw) {
                const int ih = h + kh - 1, iw = w + kw - 1;
                if (ih < 0 || ih >= H || iw < 0 || iw >= W) continue;
                s += conv.weight().value[((o * Cin + c) * 3 + kh) * 3 + kw] * x[((b * Cin + c) * H + ih) * W + iw];
              }
          // planes layout: [o][b][h][w]
          EXPECT_NEAR(y[(static_cast<std::size_t>(o) * B + b) * P + h * W + w], s, 1e-12);
        }
}

// BatchNorm2d training mode: input, γ and β gradients match finite differences.
TEST(BatchNormTest, TrainingGradientsMatchFiniteDifferences) {
  Rng rng(3);
  const Eigen::Index rows = 12;
  const int Ch = 3;
  BatchNorm2d<double> bn(Ch);
  bn.weight().value = random_vector(Ch, rng);
  bn.bias().value = random_vector(Ch, rng);
  auto x = random_vector(rows * Ch, rng, 2.0);
  const auto r = random_vector(rows * Ch, rng);
  std::vector<double> y(x.size()), dx(x.size());
  auto loss = [&] {
    bn.forward(x.data(), rows, Mode::train, y.data());
    return dot(r, y.data());
  };
  loss();
  bn.backward(r.data(), dx.data());
  const auto gw = bn.weight().grad, gb = bn.bias().grad;
  EXPECT_LE(check_gradient(x, dx, loss).max_excess, 0);
  EXPECT_LE(check_gradient(bn.weight().value, gw, loss).max_excess, 0);
  EXPECT_LE(check_gradient(bn.bias().value, gb, loss).max_excess, 0);
}

// BatchNorm2d eval mode: gradients of the affine map with running statistics.
TEST(BatchNormTest, EvalGradientsMatchFiniteDifferences) {
  Rng rng(4);
  const Eigen::Index rows = 6;
  const int Ch = 2;
  BatchNorm2d<double> bn(Ch);
  bn.weight().value = random_vector(Ch, rng);
  bn.bias().value = random_vector(Ch, rng);
  bn.running_mean() = {0.3, -0.2};
  bn.running_var() = {2.0, 0.5};
  auto x = random_vector(rows * Ch, rng);
  const auto r = random_vector(rows * Ch, rng);
  std::vector<double> y(x.size()), dx(x.size());
  auto loss = [&] {
    bn.forward(x.data(), rows, Mode::eval, y.data());
    return dot(r, y.data());
  };
  loss();
  bn.backward(r.data(), dx.data());
  const auto gw = bn.weight().grad;
  EXPECT_LE(check_gradient(x, dx, loss).max_excess, 0);
  EXPECT_LE(check_gradient(bn.weight().value, gw, loss).max_excess, 0);
}

// BatchNorm2d: running mean/var (unbiased, momentum 0.1) and the counter after one known batch.
TEST(BatchNormTest, RunningStatisticsAfterKnownBatch) {
  BatchNorm2d<double> bn(2);
  // Channel 0: 1, 2, 3, 4 (mean 2.5, biased var 1.25, unbiased 5/3); channel 1: all 7.
  const std::vector<double> x{1, 2, 3, 4, 7, 7, 7, 7};
  std::vector<double> y(8);
  bn.forward(x.data(), 4, Mode::train, y.data());
  EXPECT_DOUBLE_EQ(bn.running_mean()[0], 0.25);
  EXPECT_NEAR(bn.running_var()[0], 0.9 + 0.1 * 5.0 / 3.0, 1e-15);
  EXPECT_NEAR(bn.running_mean()[1], 0.7, 1e-15);
  EXPECT_NEAR(bn.running_var()[1], 0.9, 1e-15);
  EXPECT_EQ(bn.num_batches_tracked(), 1);
  // Normalised with the biased variance and eps = 1e-5.
  EXPECT_NEAR(y[0], (1 - 2.5) / std::sqrt(1.25 + 1e-5), 1e-12);
  EXPECT_NEAR(y[4], 0.0, 1e-12);
  // Eval uses the running statistics; it changes nothing.
  bn.forward(x.data(), 4, Mode::eval, y.data());
  EXPECT_NEAR(y[0], (1 - 0.25) / std::sqrt(bn.running_var()[0] + 1e-5), 1e-12);
  EXPECT_EQ(bn.num_batches_tracked(), 1);
}

// MaxPool 3×3 s1 p1: gradient matches finite differences for distinct values.
TEST(MaxPoolTest, GradientsMatchFiniteDifferences) {
  Rng rng(5);
  const int B = 2, Ch = 2, H = 4, W = 3;
  MaxPool3x3<double> pool(Ch, H, W);
  auto x = random_vector(static_cast<std::size_t>(B) * Ch * H * W, rng);
  const auto r = random_vector(x.size(), rng);
  std::vector<double> y(x.size()), dx(x.size());
  auto loss = [&] {
    pool.forward(x.data(), B, y.data());
    return dot(r, y.data());
  };
  loss();
  pool.backward(r.data(), dx.data());
  EXPECT_LE(check_gradient(x, dx, loss, 1e-7).max_excess, 0);
}

// MaxPool ties: each output's gradient goes to the first maximum in row-major window order.
TEST(MaxPoolTest, TiesGoToFirstMaximumInScanOrder) {
  const int H = 3, W = 3;
  MaxPool3x3<double> pool(1, H, W);
  const std::vector<double> x(9, 1.0);
  std::vector<double> y(9), dx(9);
  pool.forward(x.data(), 1, y.data());
  const std::vector<double> dy{1, 2, 3, 4, 5, 6, 7, 8, 9};
  pool.backward(dy.data(), dx.data());
  // Output (h, w) picks input (max(h−1, 0), max(w−1, 0)).
  std::vector<double> want(9, 0.0);
  for (int h = 0; h < H; ++h)
    for (int w = 0; w < W; ++w) want[std::max(h - 1, 0) * W + std::max(w - 1, 0)] += dy[h * W + w];
  EXPECT_EQ(dx, want);
  for (double v : y) EXPECT_EQ(v, 1.0);
}

// MaxPool: padding never wins over real negative values; NaN propagates.
TEST(MaxPoolTest, PaddingIsMinusInfinityAndNanPropagates) {
  MaxPool3x3<double> pool(1, 2, 2);
  std::vector<double> x{-5, -6, -7, -8}, y(4);
  pool.forward(x.data(), 1, y.data());
  EXPECT_EQ(y, (std::vector<double>{-5, -5, -5, -5}));
  x[3] = std::numeric_limits<double>::quiet_NaN();
  pool.forward(x.data(), 1, y.data());
  for (double v : y) EXPECT_TRUE(std::isnan(v));
}

// Linear: weight, bias and input gradients match finite differences.
TEST(LinearTest, GradientsMatchFiniteDifferences) {
  Rng rng(6);
  const int B = 3, in = 5, out = 4;
  Linear<double> fc(in, out);
  fc.weight().value = random_vector(fc.weight().size(), rng);
  fc.bias().value = random_vector(out, rng);
  auto x = random_vector(static_cast<std::size_t>(in) * B, rng);
  const auto r = random_vector(static_cast<std::size_t>(out) * B, rng);
  std::vector<double> y(r.size()), dx(x.size());
  auto loss = [&] {
    fc.forward(x.data(), B, y.data());
    return dot(r, y.data());
  };
  loss();
  fc.backward(r.data(), dx.data());
  const auto gw = fc.weight().grad, gb = fc.bias().grad;
  EXPECT_LE(check_gradient(x, dx, loss).max_excess, 0);
  EXPECT_LE(check_gradient(fc.weight().value, gw, loss).max_excess, 0);
  EXPECT_LE(check_gradient(fc.bias().value, gb, loss).max_excess, 0);
  // Row-major PyTorch layout: y[o] = Σ W[o][i] x[i] + b[o].
  double y00 = fc.bias().value[0];
  for (int i = 0; i < in; ++i) y00 += fc.weight().value[i] * x[i];
  fc.forward(x.data(), B, y.data());
  EXPECT_NEAR(y[0], y00, 1e-12);
}

// ReLU: gradient passes where the output is positive.
TEST(ReluTest, GradientsMatchFiniteDifferences) {
  Rng rng(7);
  auto x = random_vector(20, rng);
  const auto r = random_vector(20, rng);
  std::vector<double> y(20), g(r);
  auto loss = [&] {
    y = x;
    relu_forward(y.data(), y.size());
    return dot(r, y.data());
  };
  loss();
  relu_backward(y.data(), g.data(), g.size());
  EXPECT_LE(check_gradient(x, g, loss, 1e-7).max_excess, 0);
}

// Softmax cross-entropy: loss value and gradient (mean reduction).
TEST(CrossEntropyTest, LossAndGradient) {
  Rng rng(8);
  const int K = 4, B = 3;
  auto z = random_vector(static_cast<std::size_t>(K) * B, rng);
  const std::vector<std::int32_t> labels{2, 0, 3};
  std::vector<double> dz(z.size());
  auto loss = [&] { return softmax_cross_entropy<double>(z.data(), labels.data(), K, B, nullptr).mean_loss; };
  softmax_cross_entropy<double>(z.data(), labels.data(), K, B, dz.data());
  EXPECT_LE(check_gradient(z, dz, loss).max_excess, 0);
  const std::vector<double> flat{0, 0, 0, 0};
  EXPECT_NEAR(softmax_cross_entropy<double>(flat.data(), labels.data(), K, 1, nullptr).mean_loss, std::log(4.0), 1e-12);
  const std::vector<std::int32_t> bad{4};
  EXPECT_THROW(softmax_cross_entropy<double>(flat.data(), bad.data(), K, 1, nullptr), std::out_of_range);
}

// Dropout: in training about p of the values are zeroed and survivors scaled by 1/(1−p);
// in eval (or without an Rng) it is the identity and draws nothing; backward uses the same mask.
TEST(DropoutTest, TrainMasksAndScalesEvalIsIdentity) {
  Dropout<double> drop(0.5);
  std::vector<double> x(4000, 1.0), y(4000), g(4000);
  Rng rng(9);
  drop.forward(x.data(), x.size(), Mode::train, &rng, y.data());
  int zeros = 0;
  for (double v : y) {
    EXPECT_TRUE(v == 0.0 || v == 2.0);
    zeros += v == 0.0;
  }
  EXPECT_NEAR(zeros / 4000.0, 0.5, 0.05);
  drop.backward(x.data(), x.size(), g.data());
  EXPECT_EQ(g, y);
  const Rng before = rng;
  drop.forward(x.data(), x.size(), Mode::eval, &rng, y.data());
  EXPECT_EQ(y, x);
  EXPECT_TRUE(rng == before);
  drop.forward(x.data(), x.size(), Mode::train, nullptr, y.data());
  EXPECT_EQ(y, x);
}

}  // namespace
}  // namespace privflock::nn
