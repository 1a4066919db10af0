// Fuzz target: the tensor files of the adversary, chosen by the input's
// magic: weights ("PFLKDISC", coordinator/adversary/weights_file.hpp, read as
// a new network and into a fixed small one), optimiser state ("PFLKSGD\0",
// into the small network's optimiser) and the training set ("PFLKWSET",
// coordinator/adversary/windows.hpp). The CRC is repaired so mutations reach
// the readers. Promises: every bad input is a FileFormatError; what is
// accepted is finite, encodes, and decodes back to the same thing.
#include <cmath>
#include <cstdint>
#include <string>

#include "coordinator/adversary/trainer.hpp"
#include "coordinator/adversary/weights_file.hpp"
#include "coordinator/adversary/windows.hpp"
#include "tests/fuzz/fuzz_nn_support.hpp"
#include "tests/fuzz/fuzz_support.hpp"

using namespace privflock;

namespace {

bool all_finite(const nn::DiscriminatorNet<float>& net) {
  for (const auto* p : net.parameters())
    for (float v : p->value)
      if (!std::isfinite(v)) return false;
  return true;
}

void weights(const std::string& bytes) {
  try {
    const nn::DiscriminatorNet<float> net = decode_weights(bytes, "fuzz.bin");
    fuzz::require(all_finite(net), "accepted weights are finite");
    const std::string again = encode_weights(net);
    fuzz::require(encode_weights(decode_weights(again, "again")) == again, "weights round-trip");
  } catch (const FileFormatError&) {
  }
  static nn::DiscriminatorNet<float> small(fuzz::small_shape());
  const std::string before = encode_weights(small);
  try {
    decode_weights_into(small, bytes, "fuzz.bin");
    fuzz::require(all_finite(small), "weights read into a network are finite");
  } catch (const FileFormatError&) {
    fuzz::require(encode_weights(small) == before, "a refused file leaves the network as it was");
  }
}

void optimizer_state(const std::string& bytes) {
  static Discriminator d(fuzz::small_shape(), TrainerOptions{}, 1);
  try {
    decode_optimizer_state(d.optimizer(), d.network(), bytes, "fuzz.sgd");
    const std::string again = encode_optimizer_state(d.optimizer(), d.network());
    decode_optimizer_state(d.optimizer(), d.network(), again, "again");
    fuzz::require(encode_optimizer_state(d.optimizer(), d.network()) == again, "optimiser state round-trips");
  } catch (const FileFormatError&) {
  }
}

void training_set(const std::string& bytes) {
  try {
    const TrainingSet t = TrainingSet::decode(bytes, "fuzz.wset");
    fuzz::require(static_cast<std::size_t>(t.window_count()) * static_cast<std::size_t>(t.samples()) *
                          static_cast<std::size_t>(t.robots()) * 3 ==
                      t.windows().size(),
                  "a training set holds whole windows");
    // Bitwise (a NaN window, which decode lets through, is not == itself).
    fuzz::require(TrainingSet::decode(t.encode(), "again").encode() == t.encode(), "a training set round-trips");
  } catch (const FileFormatError&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string bytes = fuzz::bytes_of(data, size);
  fuzz::repair_crc32(bytes);
  const std::string_view magic = std::string_view(bytes).substr(0, 8);
  if (magic == std::string_view("PFLKSGD\0", 8))
    optimizer_state(bytes);
  else if (magic == "PFLKWSET")
    training_set(bytes);
  else
    weights(bytes);
  return 0;
}
