// Tensor files: a record whose element count would overflow is refused.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <string>

#include "coordinator/files/tensor_file.hpp"

namespace privflock {
namespace {

constexpr std::array<char, 8> kMagic{'T', 'E', 'S', 'T', 'F', 'I', 'L', 'E'};

// One empty tensor "t" of `shape`, written field by field (encode_tensor_file
// would compute its size), with a correct CRC.
std::string file_with_shape(const std::vector<std::int64_t>& shape) {
  ByteWriter w;
  w.raw(std::string_view(kMagic.data(), 8));
  w.u32(1);  // version
  w.u32(0);  // no header values
  w.u32(1);  // one tensor
  w.u16(1);
  w.raw("t");
  w.u8(static_cast<std::uint8_t>(DType::f32));
  w.u8(static_cast<std::uint8_t>(shape.size()));
  for (auto d : shape) w.i64(d);
  w.u64(0);  // payload size: the wrapped element count times 4
  w.u32(crc32(w.bytes()));
  return w.take();
}

// Dimensions whose product wraps to 0 in 64 bits (2^33 · 2^35 = 2^68) are refused as too large, not read
// as an empty payload under a shape that claims 2^68 elements (found by fuzzing).
TEST(TensorFileTest, RejectsElementCountsThatOverflow) {
  try {
    decode_tensor_file(file_with_shape({std::int64_t{1} << 33, std::int64_t{1} << 35}), kMagic, "t.bin");
    FAIL() << "no FileFormatError";
  } catch (const FileFormatError& e) {
    EXPECT_NE(std::string(e.what()).find("t.bin: corrupt: tensor 't' is too large"), std::string::npos) << e.what();
  }
  const TensorFile ok = decode_tensor_file(file_with_shape({0, std::int64_t{1} << 40}), kMagic, "t.bin");
  EXPECT_EQ(ok.tensors.at(0).elements(), 0);
}

}  // namespace
}  // namespace privflock
