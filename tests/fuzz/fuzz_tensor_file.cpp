// Fuzz target: the tensor container (coordinator/files/tensor_file.hpp) of
// every kind (the input's own first 8 bytes are the expected magic), as it
// comes and with its CRC repaired so mutations reach the record parser.
// Promises: every bad input is a FileFormatError; an accepted file encodes
// back to exactly its bytes, and each tensor's payload fits its shape and dtype.
#include <algorithm>
#include <array>
#include <cstring>
#include <cstdint>
#include <string>

#include "coordinator/files/tensor_file.hpp"
#include "tests/fuzz/fuzz_support.hpp"

using namespace privflock;

namespace {

void decode_and_check(const std::string& bytes) {
  std::array<char, 8> magic{};
  std::memcpy(magic.data(), bytes.data(), std::min<std::size_t>(8, bytes.size()));
  TensorFile f;
  try {
    f = decode_tensor_file(bytes, magic, "fuzz");
  } catch (const FileFormatError&) {
    return;
  }
  fuzz::require(encode_tensor_file(f) == bytes, "an accepted tensor file encodes back to its bytes");
  for (const Tensor& t : f.tensors) {
    fuzz::require(static_cast<std::uint64_t>(t.elements()) * dtype_size(t.dtype) == t.bytes.size(),
                  "a payload fits its shape");
    const std::size_t n = t.dtype == DType::f32   ? t.to_f32().size()
                          : t.dtype == DType::i32 ? t.to_i32().size()
                                                  : t.to_i64().size();
    fuzz::require(n == static_cast<std::size_t>(t.elements()), "a tensor yields its elements");
    fuzz::require(f.find(t.name) != nullptr, "every tensor can be found by name");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string bytes = fuzz::bytes_of(data, size);
  decode_and_check(bytes);
  fuzz::repair_crc32(bytes);
  decode_and_check(bytes);
  return 0;
}
