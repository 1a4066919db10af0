#include "common/det_math.hpp"

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

namespace privflock::det {

namespace {

// π/2 = kPio2_1 + kPio2_2 + kPio2_3 (+ 1e-37): the first two have 33
// significant bits, so k · kPio2_1 and k · kPio2_2 are exact for |k| < 2^20.
// (Split from π by Machin's formula in exact rational arithmetic.)
constexpr double kPio2_1 = 0x1.921fb544p+0;
constexpr double kPio2_2 = 0x1.0b4611a6p-34;
constexpr double kPio2_3 = 0x1.3198a2e037073p-69;
constexpr double kTwoOverPi = 0x1.45f306dc9c883p-1;
// For |x| < 1.6e6, k = round(x · 2/π) < 2^20, so the reduction's products are exact.
constexpr double kExactReductionLimit = 1.6e6;
constexpr double kPi = 0x1.921fb54442d18p+1;  // the double nearest π

// ln 2 = kLn2Hi + kLn2Lo; kLn2Hi has 42 significant bits, so e · kLn2Hi is
// exact for every binary exponent e of a double.
constexpr double kLn2Hi = 0x1.62e42fefa38p-1;
constexpr double kLn2Lo = 0x1.ef35793c7673p-45;
constexpr double kSqrtHalf = 0x1.6a09e667f3bcdp-1;

// Taylor series on |r| <= π/4 (+ a little, from rounding k): the first
// omitted terms are below 2^-56 relative. n! is exact in a double up to 18!,
// so each coefficient 1 / n! is the correctly rounded constant.
constexpr double inv_factorial(int n) {
  double f = 1;
  for (int i = 2; i <= n; ++i) f *= i;
  return 1.0 / f;
}

// Σ c[i] z^i by Horner's rule, from the last coefficient down: c[N-1], then
// p = c[i] + z p for i = N-2 .. 0 (one fixed order of operations).
template <std::size_t N>
double horner(double z, const std::array<double, N>& c) {
  double p = c[N - 1];
  for (std::size_t i = N - 1; i-- > 0;) p = c[i] + z * p;
  return p;
}

// The series' coefficients: (-1)^k / (first + 2k)! for k = 0 .. N-1, and 2 / (2k + 3).
template <std::size_t N>
constexpr std::array<double, N> alternating_inv_factorials(int first, double sign) {
  std::array<double, N> c{};
  for (std::size_t k = 0; k < N; ++k, sign = -sign) c[k] = sign * inv_factorial(first + 2 * static_cast<int>(k));
  return c;
}
constexpr auto kSinCoefficients = alternating_inv_factorials<8>(3, -1.0);  // -1/3!, 1/5!, ..., 1/17!
constexpr auto kCosCoefficients = alternating_inv_factorials<8>(4, 1.0);   // 1/4!, -1/6!, ..., -1/18!
constexpr std::array<double, 11> kAtanhCoefficients = {2.0 / 3,  2.0 / 5,  2.0 / 7,  2.0 / 9,  2.0 / 11, 2.0 / 13,
                                                       2.0 / 15, 2.0 / 17, 2.0 / 19, 2.0 / 21, 2.0 / 23};

// sin(r + rl) for |r| <= ~π/4, rl a correction below ulp(r):
// r + r³ (-1/3! + r² (1/5! + r² (-1/7! + ...))) up to r^17, plus rl cos r.
double sin_kernel(double r, double rl) {
  const double z = r * r;
  const double p = horner(z, kSinCoefficients);
  return r + ((r * z) * p + rl * (1.0 - 0.5 * z));
}

// cos(r + rl) for |r| <= ~π/4: 1 - r²/2 + r⁴ (1/4! + r² (-1/6! + ...)) up to
// r^18, with the rounding of 1 - r²/2 put back, minus rl sin r.
double cos_kernel(double r, double rl) {
  const double z = r * r;
  const double q = horner(z, kCosCoefficients);
  const double hz = 0.5 * z;
  const double w = 1.0 - hz;
  return w + (((1.0 - w) - hz) + ((z * z) * q - r * rl));
}

}  // namespace

double sin(double x) {
  if (!(std::fabs(x) <= std::numeric_limits<double>::max())) return x - x;  // NaN for NaN and ±inf
  if (std::fabs(x) < 0x1p-27) return x;  // sin x rounds to x (and keeps the sign of ±0)
  // Beyond the exact reduction: x mod (2π as a double) first. fmod is exact
  // (IEEE), so this stays deterministic; it loses accuracy as |x| grows.
  if (std::fabs(x) >= kExactReductionLimit) x = std::fmod(x, 2 * kPi);
  // k = round(x · 2/π); r + rl = x - k π/2 (rl: the rounding errors, kept);
  // the quadrant is k mod 4.
  const double t = x * kTwoOverPi;
  const auto k = static_cast<std::int64_t>(t + (t >= 0 ? 0.5 : -0.5));
  const double kd = static_cast<double>(k);
  const double hi = x - kd * kPio2_1;  // exact: both products are, and Sterbenz
  const double mid = kd * kPio2_2;     // exact
  const double a = hi - mid;
  const double a_err = (hi - a) - mid;  // exact: |hi| >= |mid| (Fast2Sum)
  const double lo = kd * kPio2_3;
  const double r = a - lo;
  const double rl = ((a - r) - lo) + a_err;
  switch (k & 3) {
    case 0: return sin_kernel(r, rl);
    case 1: return cos_kernel(r, rl);
    case 2: return -sin_kernel(r, rl);
    default: return -cos_kernel(r, rl);
  }
}

double log(double x) {
  if (std::isnan(x) || x < 0) return std::numeric_limits<double>::quiet_NaN();
  if (x == 0) return -std::numeric_limits<double>::infinity();
  if (x == std::numeric_limits<double>::infinity()) return x;
  int e = 0;
  double m = std::frexp(x, &e);  // exact: x = m · 2^e, m in [1/2, 1)
  if (m < kSqrtHalf) {
    m *= 2;  // exact
    --e;
  }
  // log m = log(1 + f) = 2 atanh(s), s = f / (2 + f), |s| <= 0.1716:
  // 2 atanh(s) = 2s + s R, R = Σ_{k>=1} 2 s^{2k} / (2k+1) (11 terms: the
  // first omitted one is below 2^-56 relative), and 2s = f - hfsq + s hfsq
  // with hfsq = f²/2, so log m = f - (hfsq - s (hfsq + R)).
  const double f = m - 1.0;  // exact (Sterbenz)
  const double s = f / (2.0 + f);
  const double z = s * s;
  const double r = z * horner(z, kAtanhCoefficients);
  const double hfsq = 0.5 * f * f;
  const double dk = e;
  return dk * kLn2Hi - ((hfsq - (s * (hfsq + r) + dk * kLn2Lo)) - f);
}

}  // namespace privflock::det
