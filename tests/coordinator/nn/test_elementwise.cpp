// ReLU and dropout: gradients and modes.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "coordinator/nn/elementwise.hpp"
#include "tests/coordinator/disc_test_util.hpp"

namespace privflock::nn {
namespace {

using test::check_gradient;
using test::dot;
using test::random_vector;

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
