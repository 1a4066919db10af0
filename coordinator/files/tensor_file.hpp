// A small container of named little-endian tensors with a CRC, the common
// body of the discriminator's weights file, optimiser state and training set
// (docs/weights-format.md).
//
//   offset  size  field
//   0       8     magic (file kind, e.g. "PFLKDISC")
//   8       4     u32 version
//   12      4     u32 M, number of header integers
//   16      8·M   i64 header integers (meaning set by the file kind)
//   ..      4     u32 T, number of tensors
//   then T tensor records:
//           2     u16 L, name length, 1..255
//           L     name, ASCII
//           1     u8 dtype: 1 = float32, 2 = int32, 3 = int64
//           1     u8 rank R, 0..8 (0 = scalar, one element)
//           8·R   i64 dims, each >= 0
//           8     u64 payload size in bytes, = Π dims · sizeof(dtype)
//           ..    payload, little-endian, row-major (C order)
//   end     4     u32 CRC-32 (IEEE 802.3, as zlib.crc32) of every byte before it
//
// Readers check every length against the bytes left, so a truncated or
// corrupt file is a FileFormatError with a message, never a crash.
#pragma once

#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "coordinator/files/byte_io.hpp"  // FileFormatError

namespace privflock {

enum class DType : std::uint8_t { f32 = 1, i32 = 2, i64 = 3 };

// "float32" / "int32" / "int64".
const char* to_string(DType d);
std::size_t dtype_size(DType d);
// "[512, 432]".
std::string shape_string(const std::vector<std::int64_t>& shape);

struct Tensor {
  std::string name;
  DType dtype = DType::f32;
  std::vector<std::int64_t> shape;
  std::string bytes;  // payload, little-endian

  std::int64_t elements() const;
  static Tensor from_f32(std::string name, std::vector<std::int64_t> shape, const float* data);
  static Tensor from_i32(std::string name, std::vector<std::int64_t> shape, const std::int32_t* data);
  static Tensor from_i64(std::string name, std::vector<std::int64_t> shape, const std::int64_t* data);
  // Copy the payload out; throw FileFormatError if the dtype differs.
  std::vector<float> to_f32() const;
  std::vector<std::int32_t> to_i32() const;
  std::vector<std::int64_t> to_i64() const;
};

struct TensorFile {
  std::array<char, 8> magic{};
  std::uint32_t version = 1;
  std::vector<std::int64_t> header;
  std::vector<Tensor> tensors;

  // The tensor called `name`, or nullptr.
  const Tensor* find(std::string_view name) const;
};

// Serialises `file` (header, tensors, CRC).
std::string encode_tensor_file(const TensorFile& file);
// Parses bytes made by encode_tensor_file. `source` (a path, or "<memory>")
// prefixes error messages. Throws FileFormatError if the bytes are truncated,
// have trailing data, fail the CRC, or the magic is not `expected_magic`.
TensorFile decode_tensor_file(std::string_view bytes, const std::array<char, 8>& expected_magic,
                              const std::string& source);

// CRC-32 (IEEE, reflected, as zlib.crc32), continuing from `crc` (0 to start).
std::uint32_t crc32(std::string_view bytes, std::uint32_t crc = 0);

// Whole-file I/O. read_file_bytes throws FileFormatError if the file can't be
// read; write_file_bytes is write_file_atomic (common/atomic_file.hpp: a new
// path or a regular file only) throwing FileFormatError on any failure.
std::string read_file_bytes(const std::string& path);
void write_file_bytes(const std::string& path, std::string_view bytes);

}  // namespace privflock
