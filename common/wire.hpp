// Conversions between the internal structs (flight.hpp) and the DDS types
// (idl/*.idl). Every conversion has a round-trip test (tests/common/test_wire.cpp).
#pragma once

#include <string>

#include <privflock_idl/flight.h>

#include "common/flight.hpp"

namespace privflock {

// Number of doubles in idl::FlightResult::stats (FlightStats, fixed order).
inline constexpr std::size_t kWireStatsCount = 16;

idl::FlightSpec to_idl(const FlightSpec& spec);
// Throws ConfigError naming the bad field (flight JSON, gene, rate) on an invalid spec.
FlightSpec from_idl(const idl::FlightSpec& wire);

// The last flight section decoded and what it decoded to. Every task of a run
// carries the same section, and decoding it (strict parse and range checks)
// took ~13 us of a ~1.2 ms short flight; a section equal byte for byte to the
// cached one is not decoded again (decoding is a pure function of the text).
// Only a section that decoded without error is kept. One per thread.
struct FlightSectionCache {
  std::string json;     // the section `flight` decodes; empty: nothing cached
  FlightConfig flight;
};
// As from_idl(wire), reusing `cache` for the flight section.
FlightSpec from_idl(const idl::FlightSpec& wire, FlightSectionCache& cache);

// Identity fields (run id, task id, attempt, worker id) are the caller's to set.
idl::FlightResult to_idl(const FlightResult& result);
// As above, moving the observations out of `result` instead of copying them.
idl::FlightResult to_idl(FlightResult&& result);
// Converts without judging the content (a collision count that is not one
// becomes -1); see result_problem() for validation.
FlightResult from_idl(const idl::FlightResult& wire);

// Why a received result cannot be used, or "" when it can: wrong stats count,
// non-finite statistics or a collision count that is not a whole number in
// [0, INT_MAX] on an ok result, robots / sample count / observation size not
// what the spec implies (expected_samples < 0 skips that check), non-finite
// observations, a leader id out of range.
std::string result_problem(const idl::FlightResult& wire, int expected_robots, int expected_samples);

}  // namespace privflock
