// Fuzz target: .npy files (coordinator/files/npy.hpp), as float32 windows and
// int32 labels. Promises: every bad input is a FileFormatError; an accepted
// array holds exactly the values its shape says, and writing it and reading
// it back gives the same array.
#include <cstdint>
#include <cstring>
#include <string>

#include "coordinator/files/npy.hpp"
#include "tests/fuzz/fuzz_support.hpp"

using namespace privflock;

namespace {

template <class V>
void check(const NpyArray<V>& a, NpyArray<V> (*decode)(std::string_view, const std::string&)) {
  std::uint64_t n = 1;
  for (auto d : a.shape) {
    fuzz::require(d >= 0, "dimensions are >= 0");
    n *= static_cast<std::uint64_t>(d);
  }
  fuzz::require(n == a.data.size(), "an array holds as many values as its shape says");
  const NpyArray<V> back = decode(encode_npy(a.shape, a.data), "again");
  fuzz::require(back.shape == a.shape, "write then read keeps the shape");
  fuzz::require(back.data.size() == a.data.size() &&
                    (a.data.empty() || std::memcmp(back.data.data(), a.data.data(), a.data.size() * sizeof(V)) == 0),
                "write then read keeps every value");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes = fuzz::bytes_of(data, size);
  try {
    check(decode_npy_f32(bytes, "fuzz.npy"), decode_npy_f32);
  } catch (const FileFormatError&) {
  }
  try {
    check(decode_npy_i32(bytes, "fuzz.npy"), decode_npy_i32);
  } catch (const FileFormatError&) {
  }
  return 0;
}
