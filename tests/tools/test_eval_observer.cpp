#include "tools/eval/observer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "tests/tools/eval_test_util.hpp"

namespace privflock::eval {
namespace {

// A shuffled window holds the same robot rows (each row whole: every sample
// and axis of one robot moves together) and the label follows the leader.
TEST(EvalObserver, ShuffleWindowPermutesRowsAndLabel) {
  const int C = 3, N = 6;
  std::vector<float> w(C * N * 3);
  for (int t = 0; t < C; ++t)
    for (int r = 0; r < N; ++r)
      for (int a = 0; a < 3; ++a) w[(t * N + r) * 3 + a] = 100.f * r + 10.f * t + a;
  Rng rng(5);
  const std::int32_t slot = shuffle_window(w, C, N, 4, rng);
  std::vector<bool> seen(N, false);
  for (int i = 0; i < N; ++i) {
    const int robot = static_cast<int>(w[i * 3] / 100.f);
    seen[robot] = true;
    for (int t = 0; t < C; ++t)
      for (int a = 0; a < 3; ++a) EXPECT_EQ(w[(t * N + i) * 3 + a], 100.f * robot + 10.f * t + a);
  }
  for (bool s : seen) EXPECT_TRUE(s);
  EXPECT_EQ(static_cast<int>(w[slot * 3] / 100.f), 4);
}

// The leader's slot after shuffling is uniform over the N slots.
TEST(EvalObserver, ShuffledLeaderSlotIsUniform) {
  const int C = 1, N = 4, draws = 8000;
  std::vector<int> counts(N, 0);
  Rng rng(9);
  for (int k = 0; k < draws; ++k) {
    std::vector<float> w(C * N * 3, 0.f);
    ++counts[shuffle_window(w, C, N, 1, rng)];
  }
  for (int c : counts) EXPECT_NEAR(c, draws / N, 5 * std::sqrt(draws * 0.25 * 0.75));
}

// Noise of variance σ² has that variance on every axis; σ² = 0 changes
// nothing; a negative σ² is refused.
TEST(EvalObserver, NoiseHasItsVariance) {
  FlightResult f;
  f.observations.assign(60000, 1.0f);
  Rng rng(2);
  FlightResult g = f;
  add_observation_noise(g, 0.0, rng);
  EXPECT_EQ(g.observations, f.observations);
  add_observation_noise(g, 4.0, rng);
  double sum = 0, sq = 0;
  for (float p : g.observations) {
    sum += p - 1.0;
    sq += (p - 1.0) * (p - 1.0);
  }
  const double n = static_cast<double>(g.observations.size());
  EXPECT_NEAR(sum / n, 0.0, 0.05);
  EXPECT_NEAR(sq / n, 4.0, 0.1);
  EXPECT_THROW(add_observation_noise(g, -1.0, rng), std::invalid_argument);
}

// observe() is a function of the flight, the observer and the flight key;
// the index order gives make_windows' windows, the shuffled order other ones
// with the same leader rows.
TEST(EvalObserver, ObserveIsSeededPerFlight) {
  Rng rng(4);
  const FlightResult f = test::synthetic_flight(5, 33, 2, true, rng);
  const Observer index{0.0, ObservationOrder::index, 7};
  const Observer shuffled{0.0, ObservationOrder::shuffled, 7};
  EXPECT_EQ(observe(f, 11, index, 1).data, make_windows(f, 11).data);
  const WindowSet a = observe(f, 11, shuffled, 1), b = observe(f, 11, shuffled, 1), c = observe(f, 11, shuffled, 2);
  EXPECT_EQ(a.data, b.data);
  EXPECT_EQ(a.labels, b.labels);
  EXPECT_NE(a.data, c.data);
  const Observer noisy{1.0, ObservationOrder::index, 7};
  EXPECT_NE(observe(f, 11, noisy, 1).data, observe(f, 11, index, 1).data);
  EXPECT_EQ(observe(f, 11, noisy, 1).data, observe(f, 11, noisy, 1).data);
}

}  // namespace
}  // namespace privflock::eval
