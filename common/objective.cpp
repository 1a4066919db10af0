#include "common/objective.hpp"

#include <cmath>
#include <limits>

namespace privflock {

const std::array<const char*, kMetricCount> kMetricNames{
    "alignment_mean",   "alignment_var",         "speed_penalty",
    "speed_var",        "spacing_penalty",       "spacing_var",
    "spacing_var_mean", "tracking_error_mean_m", "tracking_error_var",
};

namespace {

// The reference's speed term: 0 above the target, a fixed penalty below the
// floor, else the shortfall.
double speed_penalty(double speed_mps, const ObjectiveConfig& cfg) {
  if (speed_mps > cfg.speed_target_mps) return 0.0;
  if (speed_mps < cfg.speed_floor_mps) return cfg.speed_floor_penalty;
  return std::fabs(speed_mps - cfg.speed_target_mps);
}

// The reference's spacing term: 0 strictly inside the band, else the distance
// to the nearer edge.
double spacing_penalty(double spacing_m, const ObjectiveConfig& cfg) {
  if (cfg.spacing_min_m < spacing_m && spacing_m < cfg.spacing_max_m) return 0.0;
  return std::fmin(std::fabs(spacing_m - cfg.spacing_min_m), std::fabs(spacing_m - cfg.spacing_max_m));
}

}  // namespace

MetricVector metric_vector(const FlightStats& s, const ObjectiveConfig& cfg) {
  return {s.alignment_mean,
          s.alignment_var,
          speed_penalty(s.speed_mean_mps, cfg),
          s.speed_var,
          spacing_penalty(s.spacing_mean_m, cfg),
          s.spacing_var,
          s.spacing_var_mean,
          s.tracking_error_mean_m,
          s.tracking_error_var};
}

double flocking_loss(const MetricVector& m, const ObjectiveConfig& cfg) {
  double f = 0.0;
  for (int i = 0; i < kMetricCount; ++i) f += cfg.weights[static_cast<std::size_t>(i)] * m[static_cast<std::size_t>(i)];
  if (std::isnan(f)) return std::numeric_limits<double>::infinity();
  return f;
}

double flocking_loss(const FlightStats& stats, const ObjectiveConfig& cfg) {
  return flocking_loss(metric_vector(stats, cfg), cfg);
}

double privacy_loss(double mean_cross_entropy, const ObjectiveConfig& cfg) {
  return 1.0 / (mean_cross_entropy + cfg.gamma);
}

double genetic_loss(double flocking, double privacy, const ObjectiveConfig& cfg) {
  if (!(flocking < cfg.kappa)) return flocking;  // F ≥ κ (or NaN): privacy does not count
  return cfg.beta * flocking + (1.0 - cfg.beta) * privacy;
}

}  // namespace privflock
