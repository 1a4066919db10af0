// A flight spec (what a worker simulates) and a flight result (what it returns).
// A result is a pure function of its spec (docs/design.md "Determinism").
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "common/chromosome.hpp"
#include "common/config.hpp"

namespace privflock {

// Everything one flight depends on. Immutable during the flight.
struct FlightSpec {
  FlightConfig flight;           // world, robots, phases, rates, trajectory
  Genes genes;                   // the controller being evaluated
  int leader_id = -1;            // the leader's robot index; -1: the one the genes' leader position picks
  double observation_hz = 2.0;   // discriminator sampling rate f_D (Hz)
  std::uint64_t seed = 0;        // all randomness of the flight
};

// Raw flocking statistics over the flocking phase after the settling cut-off,
// sampled at flight.sample_hz. metric_vector() (objective.hpp) turns them into m.
struct FlightStats {
  double alignment_mean = 0;       // mean over time of φa (velocity correlation)
  double alignment_var = 0;        // variance over time of φa
  double speed_mean_mps = 0;       // mean over time of the flock's mean speed
  double speed_var = 0;            // variance over time of the flock's mean speed
  double spacing_mean_m = 0;       // mean over time of mean nearest-neighbour distance
  double spacing_var = 0;          // variance over time of mean nearest-neighbour distance
  double spacing_var_mean = 0;     // mean over time of the variance over robots of NN distance
  double tracking_error_mean_m = 0;  // leader's distance to its reference trajectory
  double tracking_error_var = 0;
  // Extras, reported but not in F by default.
  int collisions = 0;              // robot-robot contact onsets over the whole flight
  double min_separation_m = 0;     // smallest centre distance after the cut-off
  double connected_fraction = 0;   // share of samples whose proximity graph is connected
  // Contacts and crashes over the whole flight (docs/design.md "Flight model").
  int contact_steps = 0;           // physics steps in which some robot pair touched (both contact models)
  int crashed_robots = 0;          // robots crashed by the end (contact model crash)
  double first_crash_s = -1;       // time of the first crash from the start of the flight, -1: none
  bool leader_crashed = false;
};

enum class FlightStatus { ok, error };

struct FlightResult {
  FlightStatus status = FlightStatus::ok;
  std::string error;               // why, when status == error (e.g. "diverged at t=12.3 s")
  int leader_id = -1;              // index of the leader robot, [0, N)
  FlightStats stats;
  int robots = 0;                  // N
  int observation_samples = 0;     // S, discriminator samples after the cut-off
  std::vector<float> observations; // (S x N x 3) positions in metres, at f_D
  double wall_time_s = 0;          // not part of the deterministic payload
};

}  // namespace privflock
