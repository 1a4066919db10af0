#include "coordinator/files/byte_io.hpp"

namespace privflock {

void ByteReader::need(std::uint64_t n, std::string_view what) const {
  if (n > left())
    throw FileFormatError(source_ + ": truncated or corrupt: reading " + std::string(what) + " at byte " +
                          std::to_string(pos_) + " needs " + std::to_string(n) + " bytes, " + std::to_string(left()) +
                          " left");
}

std::uint64_t ByteReader::get(int n, std::string_view what) {
  need(static_cast<std::uint64_t>(n), what);
  std::uint64_t v = 0;
  for (int i = 0; i < n; ++i)
    v |= static_cast<std::uint64_t>(static_cast<unsigned char>(bytes_[pos_ + static_cast<std::size_t>(i)])) << (8 * i);
  pos_ += static_cast<std::size_t>(n);
  return v;
}

std::string_view ByteReader::raw(std::uint64_t n, std::string_view what) {
  need(n, what);
  const std::string_view s = bytes_.substr(pos_, static_cast<std::size_t>(n));
  pos_ += static_cast<std::size_t>(n);
  return s;
}

}  // namespace privflock
