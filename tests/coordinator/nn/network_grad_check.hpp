// The finite-difference check both discriminators' tests run: forward in train
// mode with a fixed dropout mask, softmax cross-entropy, backward, then every
// input and parameter gradient against central differences (check_gradient).
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "common/rng.hpp"
#include "coordinator/nn/cross_entropy.hpp"
#include "tests/coordinator/disc_test_util.hpp"

namespace privflock::test {

// `net` (double precision, initialised) on B windows `x` with `labels`, N classes.
template <class Net>
void expect_gradients_match_finite_differences(Net& net, std::vector<double> x, int B,
                                                const std::vector<std::int32_t>& labels, int N) {
  const Rng mask_rng(13);
  std::vector<double> dz(static_cast<std::size_t>(B) * N), dx(x.size());
  auto loss = [&] {
    Rng r = mask_rng;
    const double* z = net.forward(x.data(), B, nn::Mode::train, &r);
    return nn::softmax_cross_entropy(z, labels.data(), N, B, dz.data()).mean_loss;
  };
  loss();
  net.backward(dz.data(), dx.data());
  std::vector<std::vector<double>> grads;
  for (auto* p : net.parameters()) grads.push_back(p->grad);
  const auto gx = check_gradient(x, dx, loss);
  EXPECT_LE(gx.max_excess, 0) << "input, max abs error " << gx.max_abs_error;
  int i = 0;
  for (auto* p : net.parameters()) {
    const auto g = check_gradient(p->value, grads[i++], loss);
    EXPECT_LE(g.max_excess, 0) << p->name << ", max abs error " << g.max_abs_error;
  }
}

}  // namespace privflock::test
