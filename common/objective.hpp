// The objective (docs/design.md "Objective"): the metric vector m, the flocking
// loss F = b·m, the privacy loss P and the genetic loss Υ.
#pragma once

#include <array>

#include "common/config.hpp"
#include "common/flight.hpp"

namespace privflock {

inline constexpr int kMetricCount = 9;
using MetricVector = std::array<double, kMetricCount>;

// Names of m's entries, for JSON and logs.
extern const std::array<const char*, kMetricCount> kMetricNames;

// m = [mean φa, var φa, speed penalty, var speed, spacing penalty, var spacing,
//      mean per-time spacing variance, mean tracking error, var tracking error].
MetricVector metric_vector(const FlightStats& stats, const ObjectiveConfig& cfg);

// F = b·m. Lower is better; NaN never escapes (a NaN metric gives +inf).
double flocking_loss(const MetricVector& m, const ObjectiveConfig& cfg);
double flocking_loss(const FlightStats& stats, const ObjectiveConfig& cfg);

// P = 1 / (mean cross-entropy + γ). Higher when the adversary is more confident.
double privacy_loss(double mean_cross_entropy, const ObjectiveConfig& cfg);

// Υ = F if F ≥ κ, else β F + (1 − β) P.
double genetic_loss(double flocking, double privacy, const ObjectiveConfig& cfg);

// Score given to a failed flight: worse than any real one.
inline constexpr double kFailedLoss = 1e9;

}  // namespace privflock
