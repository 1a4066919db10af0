// .npy files: round trips, NumPy header rules and clear errors for bad files.
#include <gtest/gtest.h>

#include <cstring>

#include "coordinator/files/npy.hpp"
#include "tests/coordinator/disc_test_util.hpp"

namespace privflock {
namespace {

using test::error_of;

// .npy: float32 [S,C,N,3] and int32 [S] round-trip; NumPy header rules (64-byte alignment, v1.0).
TEST(NpyTest, RoundTrip) {
  test::TempDir dir("npy_roundtrip");
  std::vector<float> x(2 * 11 * 9 * 3);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = static_cast<float>(i) * 0.1f - 3.f;
  write_npy(dir.file("x.npy"), {2, 11, 9, 3}, x);
  const auto bx = read_npy_f32(dir.file("x.npy"));
  EXPECT_EQ(bx.shape, (std::vector<std::int64_t>{2, 11, 9, 3}));
  EXPECT_EQ(bx.data, x);
  const std::vector<std::int32_t> y{3, 1, 8};
  write_npy(dir.file("y.npy"), {3}, y);
  const auto by = read_npy_i32(dir.file("y.npy"));
  EXPECT_EQ(by.shape, (std::vector<std::int64_t>{3}));
  EXPECT_EQ(by.data, y);
  const std::string bytes = encode_npy({3}, y);
  EXPECT_EQ((bytes.size() - 12) % 64, 0u);
  EXPECT_EQ(bytes[6], '\x01');
  EXPECT_NE(bytes.find("'shape': (3,)"), std::string::npos);
}

std::string npy_with_header(const std::string& dict, std::size_t payload) {
  std::string h = dict;
  while ((10 + h.size() + 1) % 64) h += ' ';
  h += '\n';
  std::string out("\x93NUMPY\x01\x00", 8);
  out += static_cast<char>(h.size() & 0xFF);
  out += static_cast<char>(h.size() >> 8);
  return out + h + std::string(payload, '\0');
}

// .npy errors: fortran_order, wrong dtype, truncated payload, bad magic — each a clear FileFormatError.
TEST(NpyTest, RejectsUnsupportedFiles) {
  const auto fortran = npy_with_header("{'descr': '<f4', 'fortran_order': True, 'shape': (2, 2), }", 16);
  EXPECT_NE(error_of([&] { decode_npy_f32(fortran, "a.npy"); }).find("fortran_order"), std::string::npos);
  const auto f8 = npy_with_header("{'descr': '<f8', 'fortran_order': False, 'shape': (2,), }", 16);
  const auto msg = error_of([&] { decode_npy_f32(f8, "a.npy"); });
  EXPECT_NE(msg.find("dtype '<f8', expected '<f4'"), std::string::npos) << msg;
  const auto i8 = npy_with_header("{'descr': '<i8', 'fortran_order': False, 'shape': (2,), }", 16);
  EXPECT_NE(error_of([&] { decode_npy_i32(i8, "y.npy"); }).find("astype(np.int32)"), std::string::npos);
  const auto shortp = npy_with_header("{'descr': '<f4', 'fortran_order': False, 'shape': (3, 2), }", 20);
  EXPECT_NE(error_of([&] { decode_npy_f32(shortp, "a.npy"); }).find("truncated"), std::string::npos);
  EXPECT_NE(error_of([&] { decode_npy_f32("hello", "a.npy"); }).find("not a .npy"), std::string::npos);
  const auto ok = npy_with_header("{'descr': '<f4', 'fortran_order': False, 'shape': (3, 2), }", 24);
  EXPECT_EQ(decode_npy_f32(ok, "a.npy").data.size(), 6u);
}

// A shape whose value count overflows 64 bits (wrapping to the payload's size, here 0) is refused, never
// read as an array whose shape claims more values than it holds (found by fuzzing).
TEST(NpyTest, RejectsShapesThatOverflow) {
  const auto wraps = npy_with_header("{'descr': '<f4', 'fortran_order': False, 'shape': (4294967296, 4294967296), }", 0);
  EXPECT_NE(error_of([&] { decode_npy_f32(wraps, "a.npy"); })
                .find("a.npy: .npy shape [4294967296, 4294967296] holds too many values"),
            std::string::npos);
  const auto big = npy_with_header("{'descr': '<i4', 'fortran_order': False, 'shape': (1048576, 1048577), }", 0);
  EXPECT_NE(error_of([&] { decode_npy_i32(big, "y.npy"); }).find("holds too many values"), std::string::npos);
  const auto empty = npy_with_header("{'descr': '<f4', 'fortran_order': False, 'shape': (0, 4294967296), }", 0);
  EXPECT_EQ(decode_npy_f32(empty, "a.npy").data.size(), 0u);
}

}  // namespace
}  // namespace privflock
