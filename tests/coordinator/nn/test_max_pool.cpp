// MaxPool2d: gradients, ties, padding and NaN.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "coordinator/nn/max_pool.hpp"
#include "tests/coordinator/disc_test_util.hpp"

namespace privflock::nn {
namespace {

using test::check_gradient;
using test::dot;
using test::random_vector;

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

}  // namespace
}  // namespace privflock::nn
