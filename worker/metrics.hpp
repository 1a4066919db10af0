// Flocking statistics (docs/design.md "Objective"), computed as the reference's
// get_metrics does, from state samples taken at flight.sample_hz after the
// settling cut-off.
//
// Per sample t:
//   φa(t)      = 1/(N(N-1)) Σ_{i≠j} v_i·v_j / ((|v_i|+ε)(|v_j|+ε))   (ε = 1e-3),
//                evaluated as (|Σ u_i|² − Σ |u_i|²) / (N(N-1)), u_i = v_i / (|v_i|+ε)
//   speed(t)   = |mean_i v_i|  (the speed of the flock's mean velocity)
//   nn_i(t)    = min_{j≠i} |p_i − p_j|  (3-D nearest-neighbour distance)
//   spacing(t) = mean_i nn_i(t),  spacing_var(t) = var_i nn_i(t)  (population variance)
//   tracking error e(t) of the leader (see trajectory.hpp)
// FlightStats holds means and population variances over the samples (two
// passes, like numpy's mean/var; NaN φa samples are dropped, as the reference
// does), the smallest nn over the samples, and the share of samples whose
// proximity graph (edge when |p_i − p_j| <= sensing range) is connected.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "common/flight.hpp"
#include "worker/neighbour_grid.hpp"
#include "worker/vec3.hpp"

namespace privflock {

inline constexpr double kAlignmentEpsilon = 1e-3;

// φa for one sample; N >= 2.
double velocity_correlation(std::span<const Vec3> v, double epsilon = kAlignmentEpsilon);
// |mean velocity| for one sample.
double flock_speed(std::span<const Vec3> v);
// out[i] = distance from robot i to its nearest other robot; N >= 2.
void nearest_neighbour_distances(std::span<const Vec3> p, std::span<double> out);
// out[i] = distance from robot i to its nearest other robot still flying
// (crashed[j] == 0), or to its nearest other robot when none is: a crashed
// robot is as far from the flock as from the nearest flying robot.
void nearest_flying_distances(std::span<const Vec3> p, std::span<const std::uint8_t> crashed, std::span<double> out);
// True when the graph with an edge for every pair within range_m is connected.
// `scratch` is resized to N ints (reuse it to avoid allocation).
bool proximity_connected(std::span<const Vec3> p, double range_m, std::vector<int>& scratch);

// The same three through a cell list (worker/neighbour_grid.hpp), equal bit
// for bit: a nearest-neighbour search widens ring by ring around a robot's
// cell until no robot beyond can be nearer; a graph edge needs the 3x3x3
// block of cells at least range_m wide. The flying distances take `nn`, the
// nearest-neighbour distances, for a robot with no other robot flying.
void nearest_neighbour_distances(std::span<const Vec3> p, std::span<double> out, NeighbourGrid& grid);
void nearest_flying_distances(std::span<const Vec3> p, std::span<const std::uint8_t> crashed,
                              std::span<const double> nn, std::span<double> out, NeighbourGrid& grid,
                              std::vector<int>& scratch);
bool proximity_connected(std::span<const Vec3> p, double range_m, std::vector<int>& scratch, NeighbourGrid& grid);

// Mean and population variance (two-pass); NaN for an empty span.
struct MeanVar {
  double mean;
  double var;
};
MeanVar mean_var(std::span<const double> x);

// Accumulates samples; all buffers are sized at construction, so add_sample
// does not allocate while at most `expected_samples` samples are added.
class MetricsAccumulator {
 public:
  // `search`: the neighbourhood loops' path (all give the same statistics).
  MetricsAccumulator(int robots, double sensing_range_m, int expected_samples,
                     double epsilon = kAlignmentEpsilon, NeighbourSearch search = NeighbourSearch::automatic);

  // `crashed` (N flags, or empty: none) marks robots out of the flock: the
  // spacing statistics measure every robot's distance to the nearest robot
  // still flying (nearest_flying_distances); min_separation_m stays over all robots.
  void add_sample(std::span<const Vec3> p, std::span<const Vec3> v, double tracking_error_m,
                  std::span<const std::uint8_t> crashed = {});
  int samples() const { return static_cast<int>(speed_.size()); }

  // The statistics so far; `collisions` is passed through (counted by physics).
  FlightStats stats(int collisions) const;

 private:
  int robots_;
  double range_m_;
  double epsilon_;
  std::vector<double> alignment_, speed_, spacing_, spacing_var_, tracking_;
  std::vector<double> nn_, flying_nn_;  // per-robot scratch
  std::vector<int> graph_scratch_, members_scratch_;
  NeighbourSearch search_;
  NeighbourGrid grid_;
  double min_separation_m_;
  int connected_samples_ = 0;
};

}  // namespace privflock
