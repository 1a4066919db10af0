// The calibration digest: whether two processes fly alike (docs/design.md
// "Determinism", "Mixed pools").
//
// A flight is a pure function of its spec on one build and one kind of CPU;
// across machines it may not be (another compiler, Bullet or privflock build,
// or a CPU-dependent library). So every worker flies one fixed reference
// flight at start, through simulate_flight() as for any task, and hashes its
// full-rate trace and its result; the coordinator does the same and gives
// work only to workers whose digest equals its own. The reference flight is
// short (6 robots, 8 simulated seconds) but has every part a real flight has:
// the climb and random-velocity phases, the controllers, the sine trajectory,
// observation and actuation noise, robots close enough to touch (Bullet's
// contact path, not only the free-flight shortcut), metrics and observations.
// The digest also covers the elementary functions flights call (det::sin,
// det::log of common/det_math.hpp) at 4096 arguments each: a short flight
// calls sin a few hundred times and may miss a last-bit difference that a
// three-minute flight would hit (measured: with glibc's sin it did).
#pragma once

#include <cstdint>
#include <string>

#include "common/build_info.hpp"  // digest_hex()
#include "common/flight.hpp"
#include "worker/simulator.hpp"

namespace privflock {

struct Calibration {
  std::uint64_t digest = 0;  // never 0 (0 means "none" on the wire)
  double wall_s = 0;         // time the reference flight took here
};

// The reference flight's spec. Fixed: changing it changes every digest.
FlightSpec calibration_spec();

// FNV-1a 64 over a flight's deterministic payload: the result (status, error,
// leader, counts, every statistic, every observation) and, in that order, the
// trace (every sample's time, robot, position, velocity, flags and tracking
// error), each value as its little-endian bytes. 0 is mapped to 1.
std::uint64_t flight_digest(const FlightResult& result, const FlightTrace& trace);

// sin and log at 4096 fixed arguments each, digested as flight_digest() does.
std::uint64_t elementary_functions_digest();

// Flies the reference flight now: the digest of its flight_digest() and
// elementary_functions_digest() (as two little-endian words).
Calibration compute_calibration();

// This process's calibration, computed on first use (thread-safe) and kept.
const Calibration& calibration();

}  // namespace privflock
