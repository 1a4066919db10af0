// Elementary functions whose results do not depend on the CPU: the
// simulator's sin and the normal generator's log (docs/design.md "Determinism").
//
// glibc's libm picks an implementation at load time by CPU (ifunc): on a CPU
// with FMA and AVX2 it runs __sin_fma, __log_fma and so on, elsewhere the SSE2
// code. Both are correct to about 1 ulp, but not the same: over 10^7 random
// arguments, sin differed in the last bit for 6.9e-4 of them and log for
// 1.1e-4 (GLIBC_TUNABLES=glibc.cpu.hwcaps=-AVX2,-FMA forces the SSE2 code on
// one machine). A flight calls sin thousands of times, so a pool of FMA and
// older CPUs would fly the same spec differently.
//
// These use only IEEE-754 additions, subtractions, multiplications and
// divisions in a fixed order, with exact scaling by powers of two; the build
// compiles them with -ffp-contract=off (no fused multiply-add) and without
// -ffast-math, so every x86-64 build and CPU computes the same bits. They are
// accurate to about 1 ulp (tests/common/test_det_math.cpp compares them with
// libm and pins a few results bit for bit).
#pragma once

namespace privflock::det {

// sin(x): Cody-Waite reduction by π/2 (its products exact for |x| < 1.6e6;
// beyond that still deterministic, but less accurate), then the Taylor series
// of sin or cos on [-π/4, π/4]. NaN for a NaN or an infinity.
double sin(double x);

// Natural logarithm: x = 2^e · m with m in [√½, √2), log m = 2 atanh((m-1)/(m+1))
// by its series, plus e · ln 2 in two parts. -inf at 0, NaN below 0 or for NaN,
// +inf at +inf.
double log(double x);

}  // namespace privflock::det
