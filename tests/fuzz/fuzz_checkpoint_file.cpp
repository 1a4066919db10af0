// Fuzz target: the checkpoint container (coordinator/files/checkpoint_file.hpp),
// as it comes and with its checksum repaired so mutations reach the state
// document and the blobs. Promises: every bad input is a std::runtime_error
// (the documented failure); an accepted container encodes and decodes back
// to the same state and blobs.
#include <cstdint>
#include <stdexcept>
#include <string>

#include "coordinator/files/checkpoint_file.hpp"
#include "tests/fuzz/fuzz_support.hpp"

using namespace privflock;

namespace {

void decode_and_check(const std::string& bytes) {
  CheckpointFile c;
  try {
    c = decode_checkpoint(bytes, "fuzz.ckpt");
  } catch (const std::runtime_error&) {
    return;
  }
  const CheckpointFile back = decode_checkpoint(encode_checkpoint(c), "again");
  fuzz::require(back.state == c.state, "a container's state document round-trips");
  fuzz::require(back.blobs == c.blobs, "a container's blobs round-trip");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string bytes = fuzz::bytes_of(data, size);
  decode_and_check(bytes);
  fuzz::repair_fnv1a(bytes);
  decode_and_check(bytes);
  return 0;
}
