// CPU-independent sin and log (common/det_math.hpp): close to libm, exact at
// the special values, and pinned bit for bit, so a build or CPU that computes
// them differently fails here.
#include "common/det_math.hpp"

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>

#include <gtest/gtest.h>

#include "common/atomic_file.hpp"
#include "common/rng.hpp"

namespace privflock {
namespace {

// Distance in units in the last place between two finite doubles of one sign.
std::int64_t ulps(double a, double b) {
  const auto ia = std::bit_cast<std::int64_t>(a), ib = std::bit_cast<std::int64_t>(b);
  return ia > ib ? ia - ib : ib - ia;
}

// FNV-1a of the bit patterns of f over the arguments `args` yields.
template <class F, class Arg>
std::uint64_t digest_of(F f, Arg arg, int n) {
  std::uint64_t h = kFnvOffset;
  for (int i = 0; i < n; ++i) {
    const std::uint64_t bits = std::bit_cast<std::uint64_t>(f(arg(i)));
    h = fnv1a64(std::string_view(reinterpret_cast<const char*>(&bits), sizeof bits), h);
  }
  return h;
}

// Within 1 ulp of libm (glibc's is within 0.52 ulp of the truth, these within
// 0.8) over the trajectories' range and far beyond; about 3% of the results are
// 1 ulp apart.
TEST(DetMath, SinIsCloseToLibm) {
  Rng rng(16);
  std::int64_t worst = 0;
  int off = 0;
  const int n = 400000;
  for (int i = 0; i < n; ++i) {
    const double x = i % 2 ? rng.uniform(-4.0, 4.0) : rng.uniform(-1e5, 1e5);
    const double d = ulps(det::sin(x), std::sin(x));
    worst = std::max<std::int64_t>(worst, d);
    off += d != 0;
  }
  EXPECT_LE(worst, 1);
  EXPECT_LT(off, n / 20) << "more than 5% of the results differ from libm's";
  // Near multiples of π/2 (the reduction's hard cases) the absolute error stays tiny.
  for (int k = -2000; k <= 2000; ++k) {
    const double x = k * (M_PI / 2);
    EXPECT_NEAR(det::sin(x), std::sin(x), 1e-15) << "k = " << k;
  }
}

TEST(DetMath, SinSpecialValues) {
  EXPECT_EQ(std::bit_cast<std::uint64_t>(det::sin(0.0)), std::bit_cast<std::uint64_t>(0.0));
  EXPECT_EQ(std::bit_cast<std::uint64_t>(det::sin(-0.0)), std::bit_cast<std::uint64_t>(-0.0));
  EXPECT_EQ(det::sin(1e-300), 1e-300);
  EXPECT_EQ(det::sin(5e-324), 5e-324);
  EXPECT_EQ(det::sin(-1e-9), -1e-9);
  EXPECT_TRUE(std::isnan(det::sin(std::numeric_limits<double>::infinity())));
  EXPECT_TRUE(std::isnan(det::sin(-std::numeric_limits<double>::infinity())));
  EXPECT_TRUE(std::isnan(det::sin(std::numeric_limits<double>::quiet_NaN())));
  EXPECT_EQ(det::sin(M_PI / 2), 1.0);
  EXPECT_EQ(det::sin(M_PI / 6), std::sin(M_PI / 6));
  // Huge arguments: deterministic and in [-1, 1], not accurate.
  for (double x : {1e7, 1e12, 1e18, 1e300, -1e300}) {
    EXPECT_LE(std::fabs(det::sin(x)), 1.0) << x;
    EXPECT_EQ(det::sin(x), det::sin(x)) << x;
  }
}

TEST(DetMath, LogIsCloseToLibm) {
  Rng rng(17);
  std::int64_t worst = 0;
  const int n = 400000;
  for (int i = 0; i < n; ++i) {
    // (0, 1] as the normal generator uses it, and the whole range by exponent.
    const double x = i % 2 ? 1.0 - rng.uniform() : std::ldexp(1.0 + rng.uniform(), static_cast<int>(rng.below(2000)) - 1000);
    worst = std::max<std::int64_t>(worst, ulps(det::log(x), std::log(x)));
  }
  EXPECT_LE(worst, 1);
}

TEST(DetMath, LogSpecialValues) {
  EXPECT_EQ(std::bit_cast<std::uint64_t>(det::log(1.0)), std::bit_cast<std::uint64_t>(0.0));
  EXPECT_EQ(det::log(2.0), std::log(2.0));
  EXPECT_EQ(det::log(0.5), -std::log(2.0));
  EXPECT_EQ(det::log(0.0), -std::numeric_limits<double>::infinity());
  EXPECT_EQ(det::log(-0.0), -std::numeric_limits<double>::infinity());
  EXPECT_EQ(det::log(std::numeric_limits<double>::infinity()), std::numeric_limits<double>::infinity());
  EXPECT_TRUE(std::isnan(det::log(-1.0)));
  EXPECT_TRUE(std::isnan(det::log(std::numeric_limits<double>::quiet_NaN())));
  EXPECT_NEAR(det::log(5e-324), -744.44007192138126, 1e-12);  // the smallest subnormal
  EXPECT_NEAR(det::log(std::numeric_limits<double>::max()), 709.78271289338397, 1e-12);
}

// The bits themselves, pinned: these values were computed once on an x86-64
// build; any build or CPU on which the functions compute other bits (an FMA
// contracted in, a different evaluation order) fails here, and its flights
// would differ too.
TEST(DetMath, ResultsArePinnedBitForBit) {
  EXPECT_EQ(std::bit_cast<std::uint64_t>(det::sin(1.0)), 0x3feaed548f090ceeu);
  EXPECT_EQ(std::bit_cast<std::uint64_t>(det::sin(100.0)), 0xbfe03425b78c4db8u);
  EXPECT_EQ(std::bit_cast<std::uint64_t>(det::log(0.3)), 0xbff34378fcbda721u);
  const auto sin_arg = [](int i) { return -60.0 + 0.0137 * i; };
  const auto log_arg = [](int i) { return std::ldexp(1.0 + 0.000731 * (i % 1000), i / 1000 - 3); };
  EXPECT_EQ(digest_of([](double x) { return det::sin(x); }, sin_arg, 10000), 0x2cc2221862445831u);
  EXPECT_EQ(digest_of([](double x) { return det::log(x); }, log_arg, 10000), 0x0858a194674d93b5u);
}

}  // namespace
}  // namespace privflock
