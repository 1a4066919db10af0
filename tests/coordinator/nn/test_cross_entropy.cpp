// Softmax cross-entropy: loss and gradient.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "coordinator/nn/cross_entropy.hpp"
#include "tests/coordinator/disc_test_util.hpp"

namespace privflock::nn {
namespace {

using test::check_gradient;
using test::random_vector;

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

}  // namespace
}  // namespace privflock::nn
