// Linear: gradients by finite differences.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "coordinator/nn/linear.hpp"
#include "tests/coordinator/disc_test_util.hpp"

namespace privflock::nn {
namespace {

using test::check_gradient;
using test::dot;
using test::random_vector;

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

}  // namespace
}  // namespace privflock::nn
