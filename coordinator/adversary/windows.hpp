// Discriminator observation windows and the training set of recent flights.
//
// Slicing rule (matches the reference's GA-phase loader, utils.load_sim_data
// with stride 1): a flight's S samples after the settling cut-off are cut into
// disjoint blocks of C = W·f_D + 1 consecutive samples,
//     window k = samples [k·C, k·C + C),   k = 0 … ⌊S / C⌋ − 1,
// each covering W seconds with both ends included; leftover samples at the
// end are dropped. Each window is centred by subtracting the mean robot
// position of its first sample (the same offset for every sample of the
// window). Its label is the leader's id.
#pragma once

#include <cstdint>
#include <deque>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "common/flight.hpp"
#include "common/rng.hpp"

namespace privflock {

// Windows of one or more flights, packed for the trainer.
struct WindowSet {
  int samples = 0;                  // C, samples per window
  int robots = 0;                   // N
  std::vector<float> data;          // (count × C × N × 3), metres, centred
  std::vector<std::int32_t> labels; // (count), leader id in [0, N)

  int count() const { return static_cast<int>(labels.size()); }
  std::size_t window_size() const { return static_cast<std::size_t>(samples) * robots * 3; }
};

// Cuts `flight` into windows of `samples_per_window` samples (rule above).
// A flight with status error, or S < C, gives no windows. Throws
// std::invalid_argument if samples_per_window < 1 or the observation array's
// size is not S·N·3, or leader_id is not in [0, N) for an ok flight.
WindowSet make_windows(const FlightResult& flight, int samples_per_window);

// `count` windows of `samples_per_window` samples starting at random samples
// (each start uniform over the S - C + 1 possible ones, drawn from `rng`),
// centred as above: pretraining's windows, as the reference draws one per
// flight. A flight with status error, or S < C, gives none. Throws as make_windows.
WindowSet sample_windows(const FlightResult& flight, int samples_per_window, int count, Rng& rng);

// Appends `from`'s windows to `to` (an empty `to` takes `from`'s shape).
// Throws std::invalid_argument for windows of another shape.
void append_windows(WindowSet& to, const WindowSet& from);

// Shuffled observation order (discriminator.observation_order "shuffled"):
// an observer who tracks the robots without knowing which is which sees each
// window's robots in an arbitrary order.
//
// A uniformly random order of order.size() robots: order[i] is the robot
// shown in slot i (Fisher–Yates from the back, one rng.below() per slot
// above 0).
void draw_robot_order(std::span<int> order, Rng& rng);
// Writes the window (C × N × 3, N = order.size()) with its robots in `order`
// to `out` (slot i ← robot order[i]); returns the slot of robot `label`.
std::int32_t reorder_window(const float* window, int samples, std::span<const int> order, std::int32_t label,
                            float* out);
// Every window of `w` in its own random order, drawn from `rng` in window
// order; labels follow their leader.
void shuffle_robot_order(WindowSet& w, Rng& rng);

// The windows of the K most recent qualifying flights (flocking loss
// F ≤ threshold; docs/design.md "One generation, as data", step 6). Flights are added oldest first.
class TrainingSet {
 public:
  // robots N, samples C, max_flights K >= 1, f_threshold: the F bound.
  TrainingSet(int robots, int samples, int max_flights, double f_threshold);

  // Adds the flight's windows if it qualifies: status ok, N matches, and
  // F ≤ threshold (NaN never qualifies). Evicts the oldest flight beyond K.
  // Returns whether the flight was added. Throws std::invalid_argument if an
  // ok flight's robot count differs from N.
  bool add_flight(const FlightResult& flight, double flocking_loss);
  // Adds pre-cut windows of one flight (same N and C), unconditionally.
  void add_windows(const WindowSet& windows);

  // All windows, oldest flight first: (count × C × N × 3) and (count).
  std::span<const float> windows() const { return data_; }
  std::span<const std::int32_t> labels() const { return labels_; }
  int window_count() const { return static_cast<int>(labels_.size()); }
  int flight_count() const { return static_cast<int>(per_flight_.size()); }
  // Windows per label: N counts, entry i = windows whose leader is robot i;
  // they add up to window_count().
  std::vector<int> label_counts() const;
  int robots() const { return robots_; }
  int samples() const { return samples_; }
  int max_flights() const { return max_flights_; }
  double f_threshold() const { return f_threshold_; }

  // Checkpoint bytes (tensor container, magic "PFLKWSET", version 1, header
  // [N, C, K], threshold bits, tensors windows / labels / flight_windows).
  std::string encode() const;
  // Throws FileFormatError for bad bytes.
  static TrainingSet decode(std::string_view bytes, const std::string& source);

  friend bool operator==(const TrainingSet&, const TrainingSet&) = default;

 private:
  int robots_, samples_, max_flights_;
  double f_threshold_;
  std::vector<float> data_;
  std::vector<std::int32_t> labels_;
  std::deque<std::int32_t> per_flight_;  // windows contributed by each flight, oldest first
};

}  // namespace privflock
