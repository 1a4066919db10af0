// The checkpoint container: one file holding a JSON document (GA state,
// counters, champions, log offsets) and named binary blobs (discriminator
// weights and optimiser state, window archive, parents' windows), with a
// checksum. Written atomically (common/atomic_file.hpp), so a crash leaves the
// previous checkpoint intact.
//
// Layout (little-endian):
//   "PFCKPT01"                       8 bytes magic + version
//   u64 json_size, json bytes
//   u64 blob_count, then per blob: u64 name_size, name, u64 size, bytes
//   u64 FNV-1a 64 of everything before it
#pragma once

#include <map>
#include <string>

#include <nlohmann/json.hpp>

namespace privflock {

struct CheckpointFile {
  nlohmann::json state;
  std::map<std::string, std::string> blobs;  // name -> bytes
};

std::string encode_checkpoint(const CheckpointFile& c);
// Throws std::runtime_error ("checkpoint <what>: truncated / bad magic /
// checksum mismatch ...") on a damaged file; never reads out of bounds.
CheckpointFile decode_checkpoint(const std::string& bytes, const std::string& what);

// FNV-1a 64 of `bytes`, as 16 hex digits (experiment identity, checksums).
std::string fnv1a_hex(const std::string& bytes);

}  // namespace privflock
