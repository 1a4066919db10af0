// Helpers shared by the fuzz targets (tests/fuzz/fuzz_*.cpp) and the corpus
// generator: checksum repair, so that mutated files reach the parser behind
// their checksum, the fixed experiment the targets parse against, and the
// property check that turns a broken promise into a crash.
#pragma once

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <string_view>

#include <spdlog/spdlog.h>

#include "coordinator/files/checkpoint_file.hpp"
#include "coordinator/files/tensor_file.hpp"

namespace privflock::fuzz {

inline std::string bytes_of(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

// A promise of the code under test that the input broke: reported as a crash.
inline void require(bool ok, const char* what) {
  if (ok) return;
  std::fprintf(stderr, "fuzz: property violated: %s\n", what);
  std::abort();
}

// Fuzz targets parse hostile data on purpose; the logs they would write are noise.
inline void quiet_logs() {
  static const bool once = [] {
    spdlog::set_level(spdlog::level::off);
    return true;
  }();
  (void)once;
}

// The last 4 bytes of a tensor file are the CRC-32 of everything before them.
inline void repair_crc32(std::string& b) {
  if (b.size() < 4) return;
  const std::uint32_t crc = crc32(std::string_view(b).substr(0, b.size() - 4));
  std::memcpy(b.data() + b.size() - 4, &crc, 4);  // little-endian host (tensor_file.cpp asserts it)
}

// The last 8 bytes of a checkpoint container are the FNV-1a 64 of everything before them.
inline void repair_fnv1a(std::string& b) {
  if (b.size() < 8) return;
  const std::uint64_t h = std::strtoull(fnv1a_hex(b.substr(0, b.size() - 8)).c_str(), nullptr, 16);
  std::memcpy(b.data() + b.size() - 8, &h, 8);
}

// The experiment behind the run-checkpoint corpus: a run of seconds with a
// network of a few dozen parameters, so its checkpoint is a few KB.
inline constexpr const char* kRunExperiment = R"({
  "name": "fuzz", "seed": 3,
  "flight": {"robots": 3, "flocking_s": 6, "settle_s": 1},
  "ga": {"population": 2, "generations": 1, "selection_param": 2},
  "discriminator": {"window_s": 1, "rate_hz": 2, "conv_channels": 1, "hidden": 4, "train_flights": 2, "batch_size": 4},
  "pretrain": {"flights": 3, "epochs": 1}
})";

}  // namespace privflock::fuzz
