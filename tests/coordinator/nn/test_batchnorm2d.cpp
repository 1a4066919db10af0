// BatchNorm2d: gradients in both modes and the running statistics.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "coordinator/nn/batchnorm2d.hpp"
#include "tests/coordinator/disc_test_util.hpp"

namespace privflock::nn {
namespace {

using test::check_gradient;
using test::dot;
using test::random_vector;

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

}  // namespace
}  // namespace privflock::nn
