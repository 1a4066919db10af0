#include "coordinator/files/checkpoint_file.hpp"

#include <cstdint>
#include <cstring>
#include <stdexcept>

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

void put_u64(std::string& out, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}

void put_bytes(std::string& out, const std::string& s) {
  put_u64(out, s.size());
  out += s;
}

class Reader {
 public:
  Reader(const std::string& b, std::size_t end, const std::string& what) : b_(b), end_(end), what_(what) {}
  std::uint64_t u64() {
    need(8);
    std::uint64_t v = 0;
    for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(static_cast<unsigned char>(b_[pos_ + i])) << (8 * i);
    pos_ += 8;
    return v;
  }
  std::string bytes() {
    const std::uint64_t n = u64();
    need(n);
    std::string s = b_.substr(pos_, n);
    pos_ += n;
    return s;
  }
  std::size_t pos() const { return pos_; }
  void skip(std::size_t n) {
    need(n);
    pos_ += n;
  }

 private:
  void need(std::uint64_t n) const {
    if (n > end_ - pos_) throw std::runtime_error("checkpoint " + what_ + ": truncated");
  }
  const std::string& b_;
  std::size_t end_;
  const std::string& what_;
  std::size_t pos_ = 0;
};

}  // namespace

std::string fnv1a_hex(const std::string& bytes) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(fnv1a(bytes.data(), bytes.size())));
  return buf;
}

std::string encode_checkpoint(const CheckpointFile& c) {
  std::string out(kMagic, sizeof kMagic);
  put_bytes(out, c.state.dump());
  put_u64(out, c.blobs.size());
  for (const auto& [name, data] : c.blobs) {
    put_bytes(out, name);
    put_bytes(out, data);
  }
  put_u64(out, fnv1a(out.data(), out.size()));
  return out;
}

CheckpointFile decode_checkpoint(const std::string& b, const std::string& what) {
  if (b.size() < sizeof kMagic + 8 || std::memcmp(b.data(), kMagic, sizeof kMagic) != 0)
    throw std::runtime_error("checkpoint " + what + ": not a privflock checkpoint (bad magic or version)");
  const std::size_t body = b.size() - 8;
  Reader tail(b, b.size(), what);
  tail.skip(body);
  if (tail.u64() != fnv1a(b.data(), body)) throw std::runtime_error("checkpoint " + what + ": checksum mismatch");
  Reader r(b, body, what);
  r.skip(sizeof kMagic);
  CheckpointFile c;
  try {
    c.state = nlohmann::json::parse(r.bytes());
  } catch (const nlohmann::json::parse_error& e) {
    throw std::runtime_error("checkpoint " + what + ": bad state document: " + e.what());
  }
  const std::uint64_t n = r.u64();
  for (std::uint64_t i = 0; i < n; ++i) {
    std::string name = r.bytes();
    c.blobs[name] = r.bytes();
  }
  return c;
}

}  // namespace privflock
