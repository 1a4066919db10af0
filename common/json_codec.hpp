// JSON encodings shared by every record and checkpoint: one encoding per thing.
//
// Records (flights.jsonl, generations.jsonl, summary.json, monitor snapshots)
// are for people and plotting scripts: a number, or null when there is no
// value (NaN, ±inf). Checkpoints must round-trip exactly: a finite double is a
// JSON number (nlohmann writes the shortest representation that reads back to
// the same bits), NaN and ±inf are the strings "nan", "inf", "-inf". 64-bit
// words (RNG state, bit patterns) are "0x" + 16 hex digits, which every JSON
// reader keeps exactly.
#pragma once

#include <cstdint>
#include <limits>
#include <string>

#include <nlohmann/json.hpp>

#include "common/rng.hpp"

namespace privflock {

// Decoding errors name `what` (a JSON path or key) and the bad value.
struct CodecError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

// --- Records.
// v, or null when v is not finite.
nlohmann::json number_or_null(double v);
// A number, or NaN for null. Throws CodecError for anything else.
double number_or_nan(const nlohmann::json& j, const std::string& what);

// --- Checkpoints.
// v exactly: a number, or "nan" / "inf" / "-inf".
nlohmann::json exact_real(double v);
// Inverse of exact_real. Throws CodecError naming `what`.
double exact_real_from(const nlohmann::json& j, const std::string& what);

// "0x" + 16 lower-case hex digits.
std::string hex64(std::uint64_t v);
// Inverse of hex64. Throws CodecError naming `what`.
std::uint64_t hex64_from(const nlohmann::json& j, const std::string& what);

// `j` as a T: a JSON integer within T's range. (get<T>() casts a JSON float,
// which is undefined behaviour out of T's range, and wraps other integers.)
template <class T>
T integer_from(const nlohmann::json& j, const std::string& what) {
  if (j.is_number_unsigned()) {
    const std::uint64_t v = j.get<std::uint64_t>();
    if (v <= static_cast<std::uint64_t>(std::numeric_limits<T>::max())) return static_cast<T>(v);
  } else if (j.is_number_integer()) {
    const std::int64_t v = j.get<std::int64_t>();
    if (v >= static_cast<std::int64_t>(std::numeric_limits<T>::min()) &&
        (v < 0 || static_cast<std::uint64_t>(v) <= static_cast<std::uint64_t>(std::numeric_limits<T>::max())))
      return static_cast<T>(v);
  }
  throw CodecError(what + " must be an integer in [" + std::to_string(std::numeric_limits<T>::min()) + ", " +
                   std::to_string(std::numeric_limits<T>::max()) + "], got " + j.dump());
}

// {"words": [4 × hex64], "has_spare": bool, "spare_bits": hex64 of the cached normal}.
nlohmann::json rng_state_to_json(const Rng::State& st);
// Inverse of rng_state_to_json. Throws CodecError naming `what`.
Rng::State rng_state_from_json(const nlohmann::json& j, const std::string& what);

}  // namespace privflock
