// Small statistics for flock-eval's reports: proportions with their Wilson
// score interval, and quantiles of a sample.
#pragma once

#include <span>

namespace privflock::eval {

// z of a two-sided 95 % normal interval.
inline constexpr double kZ95 = 1.959963984540054;

struct Interval {
  double lo = 0;
  double hi = 0;
};

// The Wilson score interval of `successes` out of `trials` (Wilson 1927):
// centre (p + z²/2n) / (1 + z²/n), half-width z √(p(1−p)/n + z²/4n²) / (1 + z²/n).
// trials = 0 gives [0, 1]. Throws std::invalid_argument unless
// 0 <= successes <= trials.
Interval wilson_interval(int successes, int trials, double z = kZ95);

// The q-quantile (q in [0, 1]) of `values` with linear interpolation between
// order statistics (R's type 7, NumPy's default). NaN for no values.
double quantile(std::span<const double> values, double q);

}  // namespace privflock::eval
