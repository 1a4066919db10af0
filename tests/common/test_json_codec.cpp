#include "common/json_codec.hpp"

#include <bit>
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

namespace privflock {
namespace {

using json = nlohmann::json;

// Records: finite numbers stay, everything else is null, and null reads back as NaN.
TEST(JsonCodec, RecordsUseNullForNoValue) {
  EXPECT_EQ(number_or_null(1.5), json(1.5));
  EXPECT_TRUE(number_or_null(std::nan("")).is_null());
  EXPECT_TRUE(number_or_null(-std::numeric_limits<double>::infinity()).is_null());
  EXPECT_TRUE(std::isnan(number_or_nan(json(nullptr), "x")));
  EXPECT_EQ(number_or_nan(json(2.0), "x"), 2.0);
  EXPECT_THROW(number_or_nan(json("2"), "x"), CodecError);
}

// Checkpoints: every double, non-finite ones included, round-trips bit for bit through text.
TEST(JsonCodec, ExactRealsRoundTripThroughText) {
  const double values[] = {0.0, -0.0, 1.0 / 3.0, 1e-310, std::numeric_limits<double>::max(), -2.5e300,
                           std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
  for (double v : values) {
    const double back = exact_real_from(json::parse(exact_real(v).dump()), "v");
    EXPECT_EQ(std::bit_cast<std::uint64_t>(back), std::bit_cast<std::uint64_t>(v)) << v;
  }
  EXPECT_TRUE(std::isnan(exact_real_from(json::parse(exact_real(std::nan("")).dump()), "v")));
  try {
    exact_real_from(json("NaN"), "ga.scores[2]");
    FAIL();
  } catch (const CodecError& e) {
    EXPECT_NE(std::string(e.what()).find("ga.scores[2]"), std::string::npos);
  }
}

// 64-bit words keep every bit; malformed strings are refused with the key's name.
TEST(JsonCodec, Hex64RoundTripsAndRefusesMalformed) {
  for (std::uint64_t v : {0ull, 1ull, 0xdeadbeefcafef00dull, ~0ull}) EXPECT_EQ(hex64_from(json(hex64(v)), "w"), v);
  EXPECT_EQ(hex64(0xabcull), "0x0000000000000abc");
  EXPECT_EQ(hex64_from(json("0xFFFFFFFFFFFFFFFF"), "w"), ~0ull);
  for (const char* s : {"0x123", "123456789012345678", "0x000000000000000g", ""})
    EXPECT_THROW(hex64_from(json(s), "w"), CodecError) << s;
  EXPECT_THROW(hex64_from(json(5), "w"), CodecError);
}

// An RNG's whole state, cached normal included, round-trips: the restored generator continues identically.
TEST(JsonCodec, RngStateRoundTripContinuesIdentically) {
  Rng a(42);
  a.normal();  // leaves a cached spare
  Rng b;
  b.set_state(rng_state_from_json(json::parse(rng_state_to_json(a.state()).dump()), "rng"));
  EXPECT_TRUE(a == b);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(a.normal(), b.normal());
  json broken = rng_state_to_json(a.state());
  broken["words"].erase(0);
  EXPECT_THROW(rng_state_from_json(broken, "rng"), CodecError);
  EXPECT_THROW(rng_state_from_json(json::object(), "rng"), CodecError);
}

}  // namespace
}  // namespace privflock
