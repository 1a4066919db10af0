// The one binary codec of the coordinator's files: little-endian fixed-width
// integers, IEEE floats and length-prefixed byte strings, written to a
// growing buffer and read back with every length checked against the bytes
// left (tensor files, checkpoints, the run's blobs).
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>

namespace privflock {

// Any malformed, truncated, corrupt or mismatched data file (weights, optimiser
// state, training set, checkpoint, .npy). what() names the file and the fault.
class FileFormatError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class ByteWriter {
 public:
  void u8(std::uint8_t v) { put(v, 1); }
  void u16(std::uint16_t v) { put(v, 2); }
  void u32(std::uint32_t v) { put(v, 4); }
  void u64(std::uint64_t v) { put(v, 8); }
  void i64(std::int64_t v) { put(static_cast<std::uint64_t>(v), 8); }
  // Bytes as they are.
  void raw(std::string_view bytes) { out_.append(bytes); }
  // u64 length, then the bytes.
  void sized(std::string_view bytes) {
    u64(bytes.size());
    raw(bytes);
  }

  const std::string& bytes() const { return out_; }
  std::string take() { return std::move(out_); }

 private:
  void put(std::uint64_t v, int n) {
    for (int i = 0; i < n; ++i) out_.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
  }
  std::string out_;
};

// Reads `bytes` (which must outlive the reader) front to back. Every getter
// names what it reads; running out of bytes throws FileFormatError
// "SOURCE: truncated or corrupt: reading WHAT at byte N needs K bytes, L left".
class ByteReader {
 public:
  ByteReader(std::string_view bytes, std::string source) : bytes_(bytes), source_(std::move(source)) {}

  std::uint8_t u8(std::string_view what) { return static_cast<std::uint8_t>(get(1, what)); }
  std::uint16_t u16(std::string_view what) { return static_cast<std::uint16_t>(get(2, what)); }
  std::uint32_t u32(std::string_view what) { return static_cast<std::uint32_t>(get(4, what)); }
  std::uint64_t u64(std::string_view what) { return get(8, what); }
  std::int64_t i64(std::string_view what) { return static_cast<std::int64_t>(get(8, what)); }
  // The next n bytes.
  std::string_view raw(std::uint64_t n, std::string_view what);
  // A u64 length, then that many bytes.
  std::string_view sized(std::string_view what) { return raw(u64(what), what); }
  void skip(std::uint64_t n, std::string_view what) { raw(n, what); }

  std::size_t pos() const { return pos_; }
  std::size_t left() const { return bytes_.size() - pos_; }
  const std::string& source() const { return source_; }

 private:
  std::uint64_t get(int n, std::string_view what);
  void need(std::uint64_t n, std::string_view what) const;
  std::string_view bytes_;
  std::string source_;
  std::size_t pos_ = 0;
};

}  // namespace privflock
