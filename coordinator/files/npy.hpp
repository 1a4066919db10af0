// NumPy .npy files (format version 1.0 written; 1.0 and 2.0 read), for the
// discriminator's window arrays: float32 (S × C × N × 3) and int32 labels (S).
// Only little-endian, C-order float32 ('<f4') and int32 ('<i4') arrays.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "coordinator/files/tensor_file.hpp"  // FileFormatError

namespace privflock {

template <class V>
struct NpyArray {
  std::vector<std::int64_t> shape;
  std::vector<V> data;  // C order
};

// Encode / write an array. The product of `shape` must equal data.size()
// (std::invalid_argument otherwise); writing throws FileFormatError on I/O errors.
std::string encode_npy(const std::vector<std::int64_t>& shape, const std::vector<float>& data);
std::string encode_npy(const std::vector<std::int64_t>& shape, const std::vector<std::int32_t>& data);
void write_npy(const std::string& path, const std::vector<std::int64_t>& shape, const std::vector<float>& data);
void write_npy(const std::string& path, const std::vector<std::int64_t>& shape,
               const std::vector<std::int32_t>& data);

// Decode / read. FileFormatError (message names `source`/the path) for a bad
// magic or header, fortran_order True, a dtype other than the one asked for,
// or a payload shorter or longer than the shape says.
NpyArray<float> decode_npy_f32(std::string_view bytes, const std::string& source);
NpyArray<std::int32_t> decode_npy_i32(std::string_view bytes, const std::string& source);
NpyArray<float> read_npy_f32(const std::string& path);
NpyArray<std::int32_t> read_npy_i32(const std::string& path);

}  // namespace privflock
