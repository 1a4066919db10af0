#include "worker/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace privflock {

double velocity_correlation(std::span<const Vec3> v, double epsilon) {
  const double n = static_cast<double>(v.size());
  Vec3 sum;
  double self = 0.0;
  for (const Vec3& vi : v) {
    const Vec3 u = vi / (norm(vi) + epsilon);
    sum += u;
    self += norm2(u);
  }
  return (norm2(sum) - self) / (n * (n - 1.0));
}

double flock_speed(std::span<const Vec3> v) {
  Vec3 sum;
  for (const Vec3& vi : v) sum += vi;
  return norm(sum / static_cast<double>(v.size()));
}

void nearest_neighbour_distances(std::span<const Vec3> p, std::span<double> out) {
  const std::size_t n = p.size();
  std::fill(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(n),
            std::numeric_limits<double>::infinity());
  for (std::size_t a = 0; a < n; ++a) {
    for (std::size_t b = a + 1; b < n; ++b) {
      const double d2 = norm2(p[a] - p[b]);
      out[a] = std::min(out[a], d2);
      out[b] = std::min(out[b], d2);
    }
  }
  for (std::size_t i = 0; i < n; ++i) out[i] = std::sqrt(out[i]);
}

void nearest_flying_distances(std::span<const Vec3> p, std::span<const std::uint8_t> crashed, std::span<double> out) {
  const std::size_t n = p.size();
  for (std::size_t a = 0; a < n; ++a) {
    double flying = std::numeric_limits<double>::infinity(), any = flying;
    for (std::size_t b = 0; b < n; ++b) {
      if (b == a) continue;
      const double d2 = norm2(p[a] - p[b]);
      any = std::min(any, d2);
      if (!crashed[b]) flying = std::min(flying, d2);
    }
    out[a] = std::sqrt(std::isfinite(flying) ? flying : any);
  }
}

bool proximity_connected(std::span<const Vec3> p, double range_m, std::vector<int>& scratch) {
  const int n = static_cast<int>(p.size());
  if (n <= 1) return true;
  // scratch[0, reached) is the BFS queue of reached robots; scratch[n + i] marks i.
  scratch.assign(static_cast<std::size_t>(2 * n), 0);
  const double r2 = range_m * range_m;
  int reached = 1;
  scratch[0] = 0;
  scratch[n] = 1;
  for (int head = 0; head < reached; ++head) {
    const int a = scratch[head];
    for (int b = 0; b < n; ++b) {
      if (scratch[n + b] != 0) continue;
      if (norm2(p[a] - p[b]) <= r2) {
        scratch[n + b] = 1;
        scratch[reached++] = b;
      }
    }
  }
  return reached == n;
}

namespace {

// The smallest norm2(p[j] - q) over grid members j != self, widening ring by
// ring around q's cell until every member beyond is farther than the best so
// far; +inf when there is no such member.
double nearest_d2(std::span<const Vec3> p, const Vec3& q, int self, const NeighbourGrid& grid) {
  double best = std::numeric_limits<double>::infinity();
  const NeighbourGrid::Cell c = grid.cell_of(q);
  const int last = grid.last_ring(c);
  for (int k = 0; k <= last; ++k) {
    grid.for_ring(c, k, [&](int j) {
      if (j != self) best = std::min(best, norm2(q - p[static_cast<std::size_t>(j)]));
    });
    if (best <= grid.ring_gap2(q, k)) break;
  }
  return best;
}

}  // namespace

void nearest_neighbour_distances(std::span<const Vec3> p, std::span<double> out, NeighbourGrid& grid) {
  const int n = static_cast<int>(p.size());
  if (n < 2 || !grid.build(p, 0.0, n)) return nearest_neighbour_distances(p, out);
  for (int i = 0; i < n; ++i) out[static_cast<std::size_t>(i)] = std::sqrt(nearest_d2(p, p[static_cast<std::size_t>(i)], i, grid));
}

void nearest_flying_distances(std::span<const Vec3> p, std::span<const std::uint8_t> crashed,
                              std::span<const double> nn, std::span<double> out, NeighbourGrid& grid,
                              std::vector<int>& scratch) {
  const std::size_t n = p.size();
  scratch.clear();
  for (std::size_t i = 0; i < n; ++i)
    if (!crashed[i]) scratch.push_back(static_cast<int>(i));
  if (!grid.build(p, 0.0, static_cast<int>(std::max<std::size_t>(scratch.size(), 1)), scratch))
    return nearest_flying_distances(p, crashed, out);
  for (std::size_t a = 0; a < n; ++a) {
    const double flying = scratch.empty() ? std::numeric_limits<double>::infinity()
                                          : nearest_d2(p, p[a], static_cast<int>(a), grid);
    out[a] = std::isfinite(flying) ? std::sqrt(flying) : nn[a];
  }
}

bool proximity_connected(std::span<const Vec3> p, double range_m, std::vector<int>& scratch, NeighbourGrid& grid) {
  const int n = static_cast<int>(p.size());
  if (n <= 1) return true;
  if (!grid.build(p, range_m, 2 * n)) return proximity_connected(p, range_m, scratch);
  scratch.assign(static_cast<std::size_t>(2 * n), 0);
  const double r2 = range_m * range_m;
  int reached = 1;
  scratch[0] = 0;
  scratch[static_cast<std::size_t>(n)] = 1;
  for (int head = 0; head < reached; ++head) {
    const int a = scratch[static_cast<std::size_t>(head)];
    grid.for_block(grid.member_cell(a), [&](int b) {
      int& seen = scratch[static_cast<std::size_t>(n + b)];
      if (seen != 0 || !(norm2(p[static_cast<std::size_t>(a)] - p[static_cast<std::size_t>(b)]) <= r2)) return;
      seen = 1;
      scratch[static_cast<std::size_t>(reached++)] = b;
    });
  }
  return reached == n;
}

MeanVar mean_var(std::span<const double> x) {
  if (x.empty()) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    return {nan, nan};
  }
  double sum = 0.0;
  for (double xi : x) sum += xi;
  const double mean = sum / static_cast<double>(x.size());
  double ss = 0.0;
  for (double xi : x) ss += (xi - mean) * (xi - mean);
  return {mean, ss / static_cast<double>(x.size())};
}

// Below this many robots the all-pairs loops are as cheap as binning them
// (measured: instructions per flight at N = 25, 50 and 100).
constexpr int kMetricsGridMinRobots = 64;

MetricsAccumulator::MetricsAccumulator(int robots, double sensing_range_m, int expected_samples,
                                       double epsilon, NeighbourSearch search)
    : robots_(robots),
      range_m_(sensing_range_m),
      epsilon_(epsilon),
      nn_(static_cast<std::size_t>(robots)),
      flying_nn_(static_cast<std::size_t>(robots)),
      graph_scratch_(static_cast<std::size_t>(2 * robots)),
      search_(search),
      min_separation_m_(std::numeric_limits<double>::infinity()) {
  const auto cap = static_cast<std::size_t>(std::max(expected_samples, 0));
  for (auto* vec : {&alignment_, &speed_, &spacing_, &spacing_var_, &tracking_}) vec->reserve(cap);
}

void MetricsAccumulator::add_sample(std::span<const Vec3> p, std::span<const Vec3> v, double tracking_error_m,
                                    std::span<const std::uint8_t> crashed) {
  const double phi = velocity_correlation(v, epsilon_);
  if (!std::isnan(phi)) alignment_.push_back(phi);
  speed_.push_back(flock_speed(v));
  const bool grid = search_ == NeighbourSearch::grid ||
                    (search_ == NeighbourSearch::automatic && robots_ >= kMetricsGridMinRobots);
  if (grid)
    nearest_neighbour_distances(p, nn_, grid_);
  else
    nearest_neighbour_distances(p, nn_);
  const bool any_crashed = std::find_if(crashed.begin(), crashed.end(), [](std::uint8_t c) { return c != 0; }) !=
                           crashed.end();
  if (any_crashed && grid)
    nearest_flying_distances(p, crashed, nn_, flying_nn_, grid_, members_scratch_);
  else if (any_crashed)
    nearest_flying_distances(p, crashed, flying_nn_);
  const MeanVar nn = mean_var(any_crashed ? flying_nn_ : nn_);
  spacing_.push_back(nn.mean);
  spacing_var_.push_back(nn.var);
  for (double d : nn_) min_separation_m_ = std::min(min_separation_m_, d);
  tracking_.push_back(tracking_error_m);
  const bool connected = grid ? proximity_connected(p, range_m_, graph_scratch_, grid_)
                              : proximity_connected(p, range_m_, graph_scratch_);
  if (connected) ++connected_samples_;
}

FlightStats MetricsAccumulator::stats(int collisions) const {
  FlightStats s;
  const MeanVar ali = mean_var(alignment_);
  const MeanVar speed = mean_var(speed_);
  const MeanVar spacing = mean_var(spacing_);
  const MeanVar spacing_var = mean_var(spacing_var_);
  const MeanVar track = mean_var(tracking_);
  s.alignment_mean = ali.mean;
  s.alignment_var = ali.var;
  s.speed_mean_mps = speed.mean;
  s.speed_var = speed.var;
  s.spacing_mean_m = spacing.mean;
  s.spacing_var = spacing.var;
  s.spacing_var_mean = spacing_var.mean;
  s.tracking_error_mean_m = track.mean;
  s.tracking_error_var = track.var;
  s.collisions = collisions;
  s.min_separation_m = samples() > 0 ? min_separation_m_ : std::numeric_limits<double>::quiet_NaN();
  s.connected_fraction = samples() > 0 ? static_cast<double>(connected_samples_) / samples() : 0.0;
  return s;
}

}  // namespace privflock
