#include "tools/eval/observer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "tests/tools/eval_test_util.hpp"

namespace privflock::eval {
namespace {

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
// the index order gives make_windows' windows, the shuffled order the
// adversary's shuffle_robot_order from the observer's order seed (the same
// leader rows, labels moved with them).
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
  const WindowSet plain = make_windows(f, 11);
  ASSERT_EQ(a.count(), plain.count());
  for (int k = 0; k < a.count(); ++k)
    for (int t = 0; t < 11; ++t)
      for (int x = 0; x < 3; ++x)
        EXPECT_EQ(a.data[(static_cast<std::size_t>(k) * 11 + t) * 5 * 3 + a.labels[k] * 3 + x],
                  plain.data[(static_cast<std::size_t>(k) * 11 + t) * 5 * 3 + plain.labels[k] * 3 + x]);
  const Observer noisy{1.0, ObservationOrder::index, 7};
  EXPECT_NE(observe(f, 11, noisy, 1).data, observe(f, 11, index, 1).data);
  EXPECT_EQ(observe(f, 11, noisy, 1).data, observe(f, 11, noisy, 1).data);
}

}  // namespace
}  // namespace privflock::eval
