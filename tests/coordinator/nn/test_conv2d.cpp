// Conv2d: gradients by finite differences (double build) and the forward pass.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "coordinator/nn/conv2d.hpp"
#include "tests/coordinator/disc_test_util.hpp"

namespace privflock::nn {
namespace {

using test::check_gradient;
using test::dot;
using test::random_vector;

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

}  // namespace
}  // namespace privflock::nn
