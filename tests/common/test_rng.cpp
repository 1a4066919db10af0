// Repeatable randomness: same seed same stream, state save/restore, sane distributions.
#include <cmath>

#include <gtest/gtest.h>

#include "common/rng.hpp"

using privflock::Rng;

// The same seed gives the same stream; another seed a different one.
TEST(Rng, SeedDeterminesStream) {
  Rng a(42), b(42), c(43);
  for (int i = 0; i < 100; ++i) {
    const auto x = a.next_u64();
    EXPECT_EQ(x, b.next_u64());
    EXPECT_NE(x, c.next_u64());
  }
}

// Saving and restoring the state continues the same stream (cached normal included).
TEST(Rng, StateRoundTrip) {
  Rng a(7);
  a.normal();  // leaves a cached spare
  const Rng::State st = a.state();
  Rng b(0);
  b.set_state(st);
  EXPECT_TRUE(a == b);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(a.normal(), b.normal());
}

// Uniform stays in range; normal has roughly zero mean and unit variance.
TEST(Rng, Distributions) {
  Rng r(1);
  double sum = 0, sq = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double u = r.uniform(-2.0, 3.0);
    ASSERT_GE(u, -2.0);
    ASSERT_LT(u, 3.0);
    const double z = r.normal();
    sum += z;
    sq += z * z;
    ASSERT_LT(r.below(7), 7u);
  }
  EXPECT_NEAR(sum / n, 0.0, 0.02);
  EXPECT_NEAR(sq / n, 1.0, 0.02);
}

// Derived seeds differ by path and are stable (a flight seed must never change).
TEST(Rng, DeriveSeed) {
  EXPECT_NE(privflock::derive_seed(1, {0, 1}), privflock::derive_seed(1, {1, 0}));
  EXPECT_NE(privflock::derive_seed(1, {0}), privflock::derive_seed(2, {0}));
  static_assert(privflock::derive_seed(1, {2, 3}) == privflock::derive_seed(1, {2, 3}));
}
