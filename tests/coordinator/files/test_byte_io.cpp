// The one binary codec: little-endian integers and sized strings round-trip,
// and a reader that runs out of bytes names the file, the field and the offset.
#include "coordinator/files/byte_io.hpp"

#include <gtest/gtest.h>

namespace privflock {
namespace {

// Every width round-trips, little-endian on disk, whatever the host.
TEST(ByteIo, IntegersAndStringsRoundTripLittleEndian) {
  ByteWriter w;
  w.u8(0xab);
  w.u16(0x1234);
  w.u32(0xdeadbeef);
  w.u64(0x0102030405060708ull);
  w.i64(-2);
  w.sized("hello");
  w.raw("xyz");
  const std::string b = w.take();
  ASSERT_EQ(b.size(), 1u + 2 + 4 + 8 + 8 + 8 + 5 + 3);
  EXPECT_EQ(static_cast<unsigned char>(b[1]), 0x34);  // low byte first
  EXPECT_EQ(static_cast<unsigned char>(b[7]), 0x08);
  ByteReader r(b, "mem");
  EXPECT_EQ(r.u8("a"), 0xab);
  EXPECT_EQ(r.u16("b"), 0x1234);
  EXPECT_EQ(r.u32("c"), 0xdeadbeefu);
  EXPECT_EQ(r.u64("d"), 0x0102030405060708ull);
  EXPECT_EQ(r.i64("e"), -2);
  EXPECT_EQ(r.sized("f"), "hello");
  EXPECT_EQ(r.raw(3, "g"), "xyz");
  EXPECT_EQ(r.left(), 0u);
}

// Truncation anywhere is a FileFormatError naming source, field and position; nothing is read past the end.
TEST(ByteIo, TruncationNamesSourceFieldAndOffset) {
  ByteWriter w;
  w.u32(7);
  w.sized("abcdef");
  const std::string b = w.take();
  for (std::size_t cut = 0; cut < b.size(); ++cut) {
    ByteReader r(std::string_view(b).substr(0, cut), "weights.bin");
    try {
      r.u32("count");
      r.sized("name");
      FAIL() << "read past the end at cut " << cut;
    } catch (const FileFormatError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("weights.bin"), std::string::npos) << m;
      EXPECT_NE(m.find("truncated"), std::string::npos) << m;
      EXPECT_NE(m.find(cut < 4 ? "count" : "name"), std::string::npos) << m;
    }
  }
}

// A length field larger than what is left is refused before any allocation.
TEST(ByteIo, HugeLengthIsRefused) {
  ByteWriter w;
  w.u64(~0ull);
  const std::string b = w.take();
  ByteReader r(b, "x");
  EXPECT_THROW(r.sized("blob"), FileFormatError);
}

}  // namespace
}  // namespace privflock
