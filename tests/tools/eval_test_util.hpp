// Helpers of flock-eval's tests: synthetic flights with or without a leader
// cue, a small experiment, and a run directory made in-process.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/chromosome.hpp"
#include "common/config.hpp"
#include "common/flight.hpp"
#include "common/rng.hpp"

namespace privflock::eval::test {

// A flight of `robots` robots and `samples` observation samples: each robot
// a random walk from its own start (steps of 0.1 m per axis); with
// `leader_leaves` the leader also moves +0.5 m along x per sample.
inline FlightResult synthetic_flight(int robots, int samples, int leader, bool leader_leaves, Rng& rng) {
  FlightResult f;
  f.robots = robots;
  f.observation_samples = samples;
  f.leader_id = leader;
  f.observations.resize(static_cast<std::size_t>(samples) * robots * 3);
  std::vector<double> p(static_cast<std::size_t>(robots) * 3);
  for (auto& v : p) v = rng.uniform(-4, 4);
  for (int t = 0; t < samples; ++t)
    for (int r = 0; r < robots; ++r)
      for (int a = 0; a < 3; ++a) {
        double& x = p[static_cast<std::size_t>(r) * 3 + a];
        x += rng.normal(0, 0.1) + (leader_leaves && r == leader && a == 0 ? 0.5 : 0.0);
        f.observations[(static_cast<std::size_t>(t) * robots + r) * 3 + a] = static_cast<float>(x);
      }
  return f;
}

// A small, fast experiment: N = 5, C = 11 (5 s at 2 Hz), a small network,
// flights of 40 s with 10 s settling (5 windows each).
inline Experiment small_experiment() {
  Experiment e;
  e.name = "eval-test";
  e.seed = 3;
  e.flight.robots = 5;
  e.flight.flocking_s = 40;
  e.flight.settle_s = 10;
  e.discriminator.conv_channels = 4;
  e.discriminator.hidden = 32;
  e.pretrain.flights = 0;
  e.pretrain.epochs = 2;
  return e;
}

// Every gene at the middle of its bounds, gene 0 (spread) at `spread`.
inline std::vector<double> middle_genes(double spread = 1.5) {
  std::vector<double> g;
  for (const auto& info : kGeneSchema) g.push_back((info.lower + info.upper) / 2);
  g[0] = spread;
  return g;
}

}  // namespace privflock::eval::test
