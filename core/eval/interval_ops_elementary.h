// Branch-free exp, sinh, cosh, sin and cos with proven error bounds, so the interval loops
// over them vectorise (glibc has no vector entry points whose error bound we could trust).
// Private to core/eval: the interval operations widen these results by kElemRel/kElemAbs.
//
// Error analysis (u = 2^-53; Horner without FMA: |p^ - p| <= g(2n) sum|c_i||r|^i, g(m) = m u / (1 - m u)):
//  exp: x = k ln2 + r, |r| <= 0.3466, ln2 = kLn2Hi + kLn2Lo (kLn2Hi has 31 bits, so k kLn2Hi
//    is exact for |k| <= 1100); the error in r is <= 2u|r| + 2e-23. Taylor degree 13: the
//    remainder is <= 1e-17 relative; Horner: g(26) e^{2|r|} <= 5.8e-15 relative, coefficient
//    rounding 2.2e-16. Total < 6.2e-15 = 2^-47.2 relative, plus at most 2^-1075 absolute from
//    the final scaling when the result is subnormal.
//  sin/cos: |x| <= 2^20, x = k pi/2 + r, |r| <= 0.7854, pi/2 = kC1 + kC2 + kC3 (fdlibm's
//    pio2_1, pio2_2, pio2_2t: kC1, kC2 have <= 33 bits, so k kC1, k kC2 are exact for
//    |k| < 2^20; |pi/2 - kC1 - kC2 - kC3| < 2e-37). The error in r is <= 2u|r| + |k| 6.8e-27.
//    sin r = r + r s Q(s), cos r = 1 + s R(s) (s = r^2, Taylor to r^17 and r^16: remainders
//    < 1e-17 relative); Horner on Q, R: < 2e-15 relative to the correction, which is <= 0.11 |r|
//    (sin) or <= 0.32 (cos). Total < 1.6e-15 relative + |k| 6.8e-27 absolute.
//  sinh: |x| < 1: r + r s Q(s) with positive coefficients (Taylor to r^17), g(16) + u relative;
//    |x| >= 1: e^|x|/2 - e^-|x|/2, cancellation at most coth(1) = 1.32: < 9e-15 relative.
//  cosh: e^|x|/2 + e^-|x|/2 (no cancellation): < 6.5e-15 relative, 2^-1074 absolute.
// The widening below has a margin of 6x or more over each of these bounds.
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>

namespace surf4::ivl::elem {

// Each of these must inline into the lane loops for them to vectorise.
#define SURF4_ELEM_INLINE [[gnu::always_inline]] inline

inline constexpr double kElemRel = 0x1p-44;            // relative widening of these results
inline constexpr double kElemAbs = 0x1p-1070;          // 16 subnormal ulps
inline constexpr double kElemPerTurn = 0x1p-84;        // absolute, per quarter turn reduced
inline constexpr double kTrigMaxArg = 0x1p20;          // sin/cos reduce |x| <= kTrigMaxArg

inline constexpr double kInvLn2 = 0x1.71547652b82fep+0;
inline constexpr double kLn2Hi = 0x1.62e42feep-1;      // fdlibm ln2_hi (31 significant bits)
inline constexpr double kLn2Lo = 0x1.a39ef35793c76p-33;  // fdlibm ln2_lo
inline constexpr double kTwoOverPi = 0x1.45f306dc9c883p-1;
inline constexpr double kC1 = 0x1.921fb544p+0;         // fdlibm pio2_1 (33 bits)
inline constexpr double kC2 = 0x1.0b4611a6p-34;        // fdlibm pio2_2 (33 bits)
inline constexpr double kC3 = 0x1.3198a2e037073p-69;   // fdlibm pio2_2t
inline constexpr double kRoundMagic = 0x1.8p52;        // (t + M) - M rounds |t| < 2^51

// Round to the nearest integer (ties to even) by the magic constant; exact for |t| < 2^51.
SURF4_ELEM_INLINE double round_int(double t) { return (t + kRoundMagic) - kRoundMagic; }

// The integer value of round_int's result, as an int64.
// (In unsigned arithmetic, so that no input, however wild, is undefined behaviour.)
SURF4_ELEM_INLINE int64_t to_int(double k) {
  return static_cast<int64_t>(std::bit_cast<uint64_t>(k + kRoundMagic) - std::bit_cast<uint64_t>(kRoundMagic));
}

// 2^e for -1022 <= e <= 1023.
SURF4_ELEM_INLINE double pow2(int64_t e) { return std::bit_cast<double>(static_cast<uint64_t>(e + 1023) << 52); }

// Taylor coefficients 1/n!, each the double nearest the exact value (n! is exact in double
// up to 18!, and the division is correctly rounded at compile time).
constexpr double inv_factorial(int n) {
  double f = 1.0;
  for (int i = 2; i <= n; ++i) f *= i;
  return 1.0 / f;
}
template <int N>
inline constexpr double kF = inv_factorial(N);

// e^x * 2^Offset (Offset 0 or -1). x is clamped to [-746, 711] first: beyond, e^x is 0 or
// infinite in double (the clamp keeps the scaling exponents in range and is monotone).
template <int Offset>
SURF4_ELEM_INLINE double exp_scaled(double x) {
  x = x < -746.0 ? -746.0 : (x > 711.0 ? 711.0 : x);
  const double k = round_int(x * kInvLn2);
  const double r = (x - k * kLn2Hi) - k * kLn2Lo;
  double p = kF<13>;
  p = p * r + kF<12>;
  p = p * r + kF<11>;
  p = p * r + kF<10>;
  p = p * r + kF<9>;
  p = p * r + kF<8>;
  p = p * r + kF<7>;
  p = p * r + kF<6>;
  p = p * r + kF<5>;
  p = p * r + kF<4>;
  p = p * r + kF<3>;
  p = p * r + kF<2>;
  p = p * r + 1.0;
  p = p * r + 1.0;
  // Two exact scalings (2^k may not be a double); only the last can round (underflow).
  const int64_t e = to_int(k) + Offset;
  const int64_t e1 = e >> 1;
  return (p * pow2(e1)) * pow2(e - e1);
}

SURF4_ELEM_INLINE double exp_approx(double x) { return exp_scaled<0>(x); }

// sin(x) and cos(x) together for |x| <= kTrigMaxArg (one reduction, both series); *turns
// receives |k|, the number of quarter turns reduced, for the absolute error term.
SURF4_ELEM_INLINE void sincos_both(double x, double* sin_x, double* cos_x, double* turns) {
  const double k = round_int(x * kTwoOverPi);
  const double r = ((x - k * kC1) - k * kC2) - k * kC3;
  const double s = r * r;
  double q = -kF<17>;
  q = q * s + kF<15>;
  q = q * s - kF<13>;
  q = q * s + kF<11>;
  q = q * s - kF<9>;
  q = q * s + kF<7>;
  q = q * s - kF<5>;
  q = q * s + kF<3>;
  const double sin_r = r - r * (s * q);  // q holds -Q: the series r - r^3/3! + ...
  double c = kF<16>;
  c = c * s - kF<14>;
  c = c * s + kF<12>;
  c = c * s - kF<10>;
  c = c * s + kF<8>;
  c = c * s - kF<6>;
  c = c * s + kF<4>;
  c = c * s - kF<2>;
  const double cos_r = 1.0 + s * c;
  // sin(r + k pi/2) is sin r, cos r, -sin r, -cos r for k = 0, 1, 2, 3 (mod 4); cos(x) is
  // sin(x + pi/2), one quadrant on.
  const int64_t qs = to_int(k) & 3, qc = (qs + 1) & 3;
  const double vs = (qs & 1) ? cos_r : sin_r, vc = (qc & 1) ? cos_r : sin_r;
  *sin_x = (qs & 2) ? -vs : vs;
  *cos_x = (qc & 2) ? -vc : vc;
  *turns = std::fabs(k);
}

// sin(x) (Cos = false) or cos(x) (Cos = true): the same bits as sincos_both's.
template <bool Cos>
SURF4_ELEM_INLINE double sincos_approx(double x, double* turns) {
  double s, c;
  sincos_both(x, &s, &c, turns);
  return Cos ? c : s;
}

// sinh and cosh of |x| from the two exponentials e^|x|/2, e^-|x|/2 they share; sinh_approx
// and cosh_approx give the same bits.
struct HalfExps {
  double m, plus, minus;  // |x|, e^|x|/2, e^-|x|/2
};
SURF4_ELEM_INLINE HalfExps half_exps(double x) {
  const double m = std::fabs(x);
  return {m, exp_scaled<-1>(m), exp_scaled<-1>(-m)};
}
SURF4_ELEM_INLINE double sinh_of(HalfExps e, double x) {
  const double m = e.m, s = m * m;
  double q = kF<17>;
  q = q * s + kF<15>;
  q = q * s + kF<13>;
  q = q * s + kF<11>;
  q = q * s + kF<9>;
  q = q * s + kF<7>;
  q = q * s + kF<5>;
  q = q * s + kF<3>;
  const double small = m + m * (s * q);
  const double v = m < 1.0 ? small : e.plus - e.minus;
  return x < 0.0 ? -v : v;
}
SURF4_ELEM_INLINE double cosh_of(HalfExps e) { return e.plus + e.minus; }
SURF4_ELEM_INLINE double sinh_approx(double x) { return sinh_of(half_exps(x), x); }
SURF4_ELEM_INLINE double cosh_approx(double x) { return cosh_of(half_exps(x)); }

}  // namespace surf4::ivl::elem
