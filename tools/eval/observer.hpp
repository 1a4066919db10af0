// What an observer of the flock sees (flock-eval): the flight's positions,
// perhaps with Gaussian measurement noise, cut into the discriminator's
// windows (coordinator/adversary/windows.hpp), with the robots either in
// their index order (the paper's adversary knows which robot is which) or in
// a random order per window (an observer tracking unlabelled robots; the
// label moves with the leader).
#pragma once

#include <cstdint>

#include "common/config.hpp"  // ObservationOrder
#include "common/flight.hpp"
#include "common/rng.hpp"
#include "coordinator/adversary/windows.hpp"

namespace privflock::eval {

// Adds independent N(0, variance) noise to every coordinate (x, y, z) of the
// flight's observations, drawn from `rng` in array order. Throws
// std::invalid_argument for a negative or non-finite variance; 0 draws nothing.
void add_observation_noise(FlightResult& flight, double variance, Rng& rng);

struct Observer {
  double noise_variance = 0;  // σ², m²
  ObservationOrder order = ObservationOrder::index;
  std::uint64_t seed = 0;     // with each flight's key, seeds its noise and its orders
};

// The windows `observer` sees of one flight (every disjoint window of C
// samples): noise from Rng(derive_seed(seed, {noise tag, flight_key})), then
// the windows, then (shuffled) each window's order from
// Rng(derive_seed(seed, {order tag, flight_key})), as the adversary's own
// shuffled observation order draws them (shuffle_robot_order). Every σ² draws the same
// standard normals (common random numbers between noise levels).
WindowSet observe(const FlightResult& flight, int samples_per_window, const Observer& observer,
                  std::uint64_t flight_key);

}  // namespace privflock::eval
