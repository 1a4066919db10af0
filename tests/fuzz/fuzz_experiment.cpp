// Fuzz target: an experiment file's text (common/config.hpp parse_experiment_text:
// the strict JSON reader, then the schema's types, ranges and cross-key rules).
// Promises: every bad input is a ConfigError; an accepted experiment's resolved
// JSON reads back to the same experiment, through the strict reader too, and
// its flight section travels to a worker and back (common/wire.hpp).
#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "common/config.hpp"
#include "common/wire.hpp"
#include "tests/fuzz/fuzz_support.hpp"

using namespace privflock;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text = fuzz::bytes_of(data, size);
  Experiment e;
  try {
    e = parse_experiment_text(text);
  } catch (const ConfigError&) {
    return 0;
  }
  const nlohmann::json j = to_json(e);
  fuzz::require(to_json(parse_experiment(j)) == j, "an accepted experiment's JSON reads back to itself");
  fuzz::require(to_json(parse_experiment_text(j.dump())) == j, "the strict reader accepts what to_json writes");
  FlightSpec spec;
  spec.flight = e.flight;
  spec.observation_hz = e.discriminator.rate_hz;
  spec.genes = hand_tuned_genes(0.0, 0.0);
  fuzz::require(to_json(from_idl(to_idl(spec)).flight) == to_json(e.flight), "a flight section survives the wire");
  return 0;
}
