#include "tools/eval/stats.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

namespace privflock::eval {
namespace {

// The Wilson interval matches published values (5/10: 0.2366–0.7634; 0/10:
// 0–0.2775; 10/10: 0.7225–1; Newcombe 1998's 81/263: 0.2553–0.3662).
TEST(EvalStats, WilsonIntervalKnownValues) {
  const Interval half = wilson_interval(5, 10);
  EXPECT_NEAR(half.lo, 0.23659, 1e-4);
  EXPECT_NEAR(half.hi, 0.76341, 1e-4);
  const Interval none = wilson_interval(0, 10);
  EXPECT_EQ(none.lo, 0.0);
  EXPECT_NEAR(none.hi, 0.27753, 1e-4);
  const Interval all = wilson_interval(10, 10);
  EXPECT_NEAR(all.lo, 0.72247, 1e-4);
  EXPECT_NEAR(all.hi, 1.0, 1e-12);
  const Interval mid = wilson_interval(81, 263);
  EXPECT_NEAR(mid.lo, 0.2553, 1e-4);
  EXPECT_NEAR(mid.hi, 0.3662, 1e-4);
}

// No trials give [0, 1]; impossible counts are refused.
TEST(EvalStats, WilsonIntervalEdges) {
  const Interval empty = wilson_interval(0, 0);
  EXPECT_EQ(empty.lo, 0.0);
  EXPECT_EQ(empty.hi, 1.0);
  EXPECT_THROW(wilson_interval(3, 2), std::invalid_argument);
  EXPECT_THROW(wilson_interval(-1, 2), std::invalid_argument);
}

// Quantiles interpolate between order statistics (NumPy's default); none is NaN.
TEST(EvalStats, QuantileInterpolates) {
  const std::vector<double> v{4, 1, 3, 2};
  EXPECT_DOUBLE_EQ(quantile(v, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(quantile(v, 0.25), 1.75);
  EXPECT_DOUBLE_EQ(quantile(v, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(quantile(v, 1.0), 4.0);
  EXPECT_TRUE(std::isnan(quantile(std::vector<double>{}, 0.5)));
}

}  // namespace
}  // namespace privflock::eval
