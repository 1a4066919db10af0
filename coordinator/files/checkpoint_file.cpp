#include "coordinator/files/checkpoint_file.hpp"

#include <cstdint>
#include <cstring>
#include <stdexcept>

#include "coordinator/files/byte_io.hpp"

namespace privflock {

namespace {

constexpr char kMagic[8] = {'P', 'F', 'C', 'K', 'P', 'T', '0', '1'};

std::uint64_t fnv1a(const char* p, std::size_t n) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (std::size_t i = 0; i < n; ++i) {
    h ^= static_cast<unsigned char>(p[i]);
    h *= 0x100000001b3ull;
  }
  return h;
}

}  // namespace

std::string fnv1a_hex(const std::string& bytes) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(fnv1a(bytes.data(), bytes.size())));
  return buf;
}

std::string encode_checkpoint(const CheckpointFile& c) {
  ByteWriter w;
  w.raw(std::string_view(kMagic, sizeof kMagic));
  w.sized(c.state.dump());
  w.u64(c.blobs.size());
  for (const auto& [name, data] : c.blobs) {
    w.sized(name);
    w.sized(data);
  }
  w.u64(fnv1a(w.bytes().data(), w.bytes().size()));
  return w.take();
}

CheckpointFile decode_checkpoint(const std::string& b, const std::string& what) {
  if (b.size() < sizeof kMagic + 8 || std::memcmp(b.data(), kMagic, sizeof kMagic) != 0)
    throw std::runtime_error("checkpoint " + what + ": not a privflock checkpoint (bad magic or version)");
  const std::size_t body = b.size() - 8;
  ByteReader tail(std::string_view(b).substr(body), "checkpoint " + what);
  if (tail.u64("checksum") != fnv1a(b.data(), body)) throw std::runtime_error("checkpoint " + what + ": checksum mismatch");
  ByteReader r(std::string_view(b).substr(0, body), "checkpoint " + what);
  r.skip(sizeof kMagic, "magic");
  CheckpointFile c;
  try {
    c.state = nlohmann::json::parse(r.sized("state document"));
  } catch (const nlohmann::json::exception& e) {  // a syntax error, or a number beyond a double's range
    throw std::runtime_error("checkpoint " + what + ": bad state document: " + e.what());
  }
  const std::uint64_t n = r.u64("blob count");
  for (std::uint64_t i = 0; i < n; ++i) {
    std::string name(r.sized("blob name"));
    c.blobs[name] = std::string(r.sized("blob '" + name + "'"));
  }
  return c;
}

}  // namespace privflock
