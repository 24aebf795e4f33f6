// Branch-free exp, log, sinh, cosh, sin and cos with proven error bounds, so that the interval loops
// over them vectorise (glibc has no vector entry points whose error bound we could trust), and
// tight: each result is a double-double rounded once, within 2 ulps of the exact value.
// Private to core/eval.
//
// How a bound is made (enclose_down/up): the kernel gives h + l (a double-double) and an
// absolute error bound a of its own (0 but for sin/cos, see below); the bound is
// RN(h + (l -+ a)) moved kElemSteps = 2 ulps outward (by the bit pattern, step_down/step_up).
// Why 2 ulps are enough: with u = 2^-53, RN(z) is within u|RN(z)| of z, and every error below
// stays under 0.72u |y| relative (plus a); one ulp step away from a double q is at least
// u|q| (1 - 2^-52) in the normal range and 2^-1074 below it, so two steps cover
// (1 + 0.72) u |y| (1 + 2u) + the rounding of l -+ a (< u^2 |y|) < kElemErrUlps u |y| with
// kElemErrUlps = 1.75. In the subnormal range exp's final scaling rounds once more
// (<= 2^-1075), still within the two subnormal steps (see exp). tan, a quotient of sin and
// cos, has its own bound and 3 steps (tan_dd). ElementaryKernelsMeetTheirErrorBounds measures
// the error against MPFR in units of u |RN(h + l)| and checks it against these claims.
//
// Error-free transformations (exact in round-to-nearest, no FMA needed): two_sum (any a, b),
// fast_two_sum (|a| >= |b|), two_prod and two_square (one fma where the CPU has it, else
// Dekker's split; exact unless the product is below 2^-968, where the error term underflows:
// at most 2^-1070 absolute, against results >= 1/2 where that can happen).
// Horner without FMA: each step q' = q s + c rounds twice; with the small arguments here the
// later terms shrink fast and the error of a polynomial P is < 1.6u |P| + coefficient
// rounding (< u/2 relative each): the bounds below use 2.1u for each polynomial.
//
//  exp: x = k ln2 + r, |r| <= 0.3466 (k = RN(x/ln2), the product rounding moves x/ln2 by
//    < 2^-42). ln2 = kLn2Hi + kLn2Mid + kLn2Lo: kLn2Hi, kLn2Mid have <= 42 and <= 39 bits,
//    so k kLn2Hi, k kLn2Mid are exact for |k| <= 1100, x - k kLn2Hi is exact (Sterbenz), the
//    next difference is kept exactly by two_sum, and only k kLn2Lo rounds: r = rh + rl with
//    |rl| <= u|rh| and an error < 2^-100 (|ln2 - the three| < 8e-40). Then
//      e^r = 1 + rh + rh^2/2 + rh^3 P(rh) + rl e^rh,  P = 1/3! + rh/4! + ... + rh^10/13!
//    (Taylor remainder < 5.9e-18 = 0.053u). rh^2 = p + pe exactly (two_square); 1 + rh and
//    + p/2 are summed by fast_two_sum, so the only rounded parts are the tail
//    |rh p P| <= 0.0076 (relative error < 5.5u: P 2.1u, the products 2u, dropping pe u), the
//    term rl (1 + rh) for rl e^rh (error < 0.03u) and the sum of the small parts (< 0.01u):
//    with the remainder < 0.14u absolute, 0.19u relative to e^r >= 0.707. The scalings by
//    2^k are exact for normal results; a subnormal result rounds once more, by <= 2^-1075
//    absolute, and then 1.19u |y| + 2^-1075 < 2 2^-1074, two subnormal steps.
//  cosh: m = |x| < 40: e^m/2 + e^-m/2 as the sum of two double-doubles: e^m's (normalised
//    by fast_two_sum, exactly) and its reciprocal (RN(1/h) and the exact residual by
//    two_prod: the relative error of e^m plus < 4u^2), scaled exactly by 2^(-+k-1), the
//    heads summed by fast_two_sum: 0.19u relative (no cancellation) plus < 0.02u for the sum
//    of the tails. m >= 40: e^m/2 alone, e^-2m < 2^-115 relative.
//  sinh: m < 0.5: m + m s Q(s), s = m^2, Q = 1/3! + s/5! + ... + s^7/17! (positive terms):
//    the correction is <= 0.0418 m and its relative error < 5.6u (Q 2.1u, s, s Q, m (s Q)
//    and coefficient rounding): < 0.24u relative. 0.5 <= m < 40: the difference of the two
//    double-doubles; their errors are 0.19u each relative to cosh m, so < 0.19u coth(0.5) =
//    0.42u relative to sinh m, plus < 0.03u for the tails. m >= 40: as cosh.
//  sin/cos: |x| <= 2^20, x = k pi/2 + r, |r| <= 0.7854, pi/2 = kC1 + kC2 + kC3 (fdlibm's
//    pio2_1, pio2_2, pio2_2t: kC1, kC2 have <= 33 bits, so k kC1, k kC2 are exact for
//    |k| < 2^20; |pi/2 - kC1 - kC2 - kC3| < 1.1e-37). x - k kC1 is exact, the difference with
//    k kC2 is kept by two_sum, k kC3 rounds (< u 2^-68.7 |k|), and r = rh + rl by two_sum:
//    the absolute error of rh + rl is < |k| 2.4e-37 < |k| kElemPerTurn (2^-118 = 3.0e-36),
//    which the bounds add as a (sin and cos are 1-Lipschitz).
//      sin r = rh + rh p S(p) + rl (1 - p/2),  S = -1/3! + p/5! - ... - p^7/17!  (p = RN(rh^2))
//    (Taylor to r^17: remainder < 2^-62 relative): the tail is <= 0.103 |r| with relative
//    error < 5.1u (S 2.1u, p, rh p, the product), the sum of the small parts < 0.11u |r|:
//    < 0.64u |r| <= 0.71u |sin r| (|sin r| >= 0.9 |r|).
//      cos r = (1 - p/2) - pe/2 + p^2 C(p) - rl rh,  C = 1/4! - p/6! + ... + p^8/18!
//    (two_square for p + pe; remainder < 2^-68): the tail <= 0.016 with error < 5.6u, the
//    small parts < 0.02u: < 0.15u relative to cos r >= 0.707.
//  log: x = 2^e m, m in (0.7071, 1.4143] (subnormal x scaled by 2^54 first, exactly),
//    f = m - 1 exact (Sterbenz), log m = 2 atanh(s), s = f / (2 + f), |s| <= 0.1716:
//    2 + f = dh + dl (fast_two_sum), s = sh + sl with sh = RN(f / dh) and sl from the exact
//    residual f - sh dh (two_prod; f - its head is exact by Sterbenz): |sl| <= 2u|sh|, its
//    own error < 4u |sl| and the dl term < u^2 |s|. Then
//      log x = e ln2 + 2s + 2 sh w T(w),  w = RN(sh^2),  T = 1/3 + w/5 + ... + w^10/23
//    (remainder < 2^-65 relative to s): the tail is <= 0.0101 |2s| and <= 0.0035, with
//    relative error < 5.6u (T 2.1u, w 2u, the two products); ln2 in three parts as in exp
//    (e kLn2Hi, e kLn2Mid exact for |e| <= 1076); e kLn2Hi + 2sh by two_sum. e = 0: the
//    result is log m itself, within 0.06u + 0.02u (the tails' sum) relative; e != 0: the
//    result is >= 0.3466 in magnitude and the absolute errors (< 0.02u tail, < 0.01u sums,
//    < 2^-100 from ln2) are < 0.1u relative.
// kElemErrUlps (1.75) covers every one of these (the largest, sin, is 1 + 0.71 + 0.01).
// (The same steps bound the results near underflow: sinh and sin of tiny arguments are the
// argument plus a correction that underflows by at most 2^-1074 twice, within the 2 steps.)
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>

namespace surf4::ivl::elem {

// Each of these must inline into the lane loops for them to vectorise.
#define SURF4_ELEM_INLINE [[gnu::always_inline]] inline

inline constexpr int kElemSteps = 2;               // ulps each bound is moved outward
inline constexpr double kElemErrUlps = 1.75;       // proven error of RN(h + l), in u |RN(h + l)|
inline constexpr double kElemPerTurn = 0x1p-118;   // absolute, per quarter turn reduced
inline constexpr double kTrigMaxArg = 0x1p20;      // sin/cos reduce |x| <= kTrigMaxArg

inline constexpr double kInvLn2 = 0x1.71547652b82fep+0;
inline constexpr double kLn2Hi = 0x1.62e42feep-1;         // fdlibm ln2_hi (42 significant bits)
inline constexpr double kLn2Mid = 0x1.a39ef35794p-33;     // the next 39 bits of ln2
inline constexpr double kLn2Lo = -0x1.c4c67fc0d0951p-76;  // ln2 - kLn2Hi - kLn2Mid, rounded
inline constexpr double kTwoOverPi = 0x1.45f306dc9c883p-1;
inline constexpr double kC1 = 0x1.921fb544p+0;         // fdlibm pio2_1 (33 bits)
inline constexpr double kC2 = 0x1.0b4611a6p-34;        // fdlibm pio2_2 (33 bits)
inline constexpr double kC3 = 0x1.3198a2e037073p-69;   // fdlibm pio2_2t
inline constexpr double kRoundMagic = 0x1.8p52;        // (t + M) - M rounds |t| < 2^51
inline constexpr double kSplit = 134217729.0;          // 2^27 + 1, Dekker's splitter
inline constexpr double kSqrt2 = 0x1.6a09e667f3bcdp+0;  // where log's reduction halves m

// Round to the nearest integer (ties to even) by the magic constant; exact for |t| < 2^51.
SURF4_ELEM_INLINE double round_int(double t) { return (t + kRoundMagic) - kRoundMagic; }

// The integer value of round_int's result, as an int64.
// (In unsigned arithmetic, so that no input, however wild, is undefined behaviour.)
SURF4_ELEM_INLINE int64_t to_int(double k) {
  return static_cast<int64_t>(std::bit_cast<uint64_t>(k + kRoundMagic) - std::bit_cast<uint64_t>(kRoundMagic));
}

// 2^e for -1022 <= e <= 1023.
SURF4_ELEM_INLINE double pow2(int64_t e) { return std::bit_cast<double>(static_cast<uint64_t>(e + 1023) << 52); }

// q moved n ulps down (n >= 1, small), through zero and the subnormals, saturating at -inf;
// +inf counts as the double after DBL_MAX (so a lower bound that overflowed becomes
// DBL_MAX moved n - 1 ulps down: finite, as canonical() requires); q must not be NaN. By the
// signed position of q among the doubles (-0 and +0 both at 0), in integer arithmetic without
// selects or floating-point compares, so that it vectorises and, alone in a scalar loop, does
// not branch on q's sign. (A compare GCC can prove on some path, as after a clamp, leaves a
// trapping compare on the other path alone, and then the loop is not if-converted.)
SURF4_ELEM_INLINE double step_down(double q, int64_t n) {
  constexpr int64_t kInfBits = 0x7ff0000000000000;
  const uint64_t bits = std::bit_cast<uint64_t>(q);
  const int64_t m = static_cast<int64_t>(bits & 0x7fffffffffffffffu);
  const int64_t neg = -static_cast<int64_t>(bits >> 63);  // all ones for a negative sign
  int64_t s = ((m ^ neg) - neg) - n;                      // the position, moved
  s = s < -kInfBits ? -kInfBits : s;
  const int64_t sign = s >> 63;  // arithmetic (C++20)
  const uint64_t mag = static_cast<uint64_t>((s ^ sign) - sign);
  return std::bit_cast<double>(mag | (static_cast<uint64_t>(sign) & 0x8000000000000000u));
}
// q moved n ulps up (likewise, -inf counting as the double before -DBL_MAX).
SURF4_ELEM_INLINE double step_up(double q, int64_t n) { return -step_down(-q, n); }

// ---- error-free transformations ----

struct Dd {
  double h, l;  // the value h + l
};

SURF4_ELEM_INLINE Dd two_sum(double a, double b) {
  const double s = a + b, bb = s - a;
  return {s, (a - (s - bb)) + (b - bb)};
}
SURF4_ELEM_INLINE Dd fast_two_sum(double a, double b) {  // |a| >= |b| or a = 0
  const double s = a + b;
  return {s, b - (s - a)};
}
// With a hardware FMA the product's error is one fma (exact likewise, and cheaper); without
// one, std::fma would be a slow library call, so Dekker's split instead.
SURF4_ELEM_INLINE Dd two_prod(double a, double b) {
  const double p = a * b;
#ifdef __FMA__
  return {p, std::fma(a, b, -p)};
#else
  const double ca = kSplit * a, ah = ca - (ca - a), al = a - ah;
  const double cb = kSplit * b, bh = cb - (cb - b), bl = b - bh;
  return {p, ((ah * bh - p) + ah * bl + al * bh) + al * bl};
#endif
}
SURF4_ELEM_INLINE Dd two_square(double a) {
#ifdef __FMA__
  return two_prod(a, a);
#else
  const double c = kSplit * a, hi = c - (c - a), lo = a - hi, p = a * a;
  return {p, ((hi * hi - p) + 2.0 * hi * lo) + lo * lo};
#endif
}

// The bounds of an enclosure of h + l with absolute error err besides the kernel's relative
// one (see the top): 2 ulps outside RN(h + (l -+ err)) (an overflowed lower bound ends below
// DBL_MAX, see step_down).
SURF4_ELEM_INLINE double enclose_down(Dd v, double err) { return step_down(v.h + (v.l - err), kElemSteps); }
SURF4_ELEM_INLINE double enclose_up(Dd v, double err) { return step_up(v.h + (v.l + err), kElemSteps); }

// Taylor coefficients 1/n!, each the double nearest the exact value (n! is exact in double
// up to 18!, and the division is correctly rounded at compile time).
constexpr double inv_factorial(int n) {
  double f = 1.0;
  for (int i = 2; i <= n; ++i) f *= i;
  return 1.0 / f;
}
template <int N>
inline constexpr double kF = inv_factorial(N);

// ---- exp ----

// e^x = 2^k (s.h + s.l) (see the top), x clamped to [-746, 711] first: beyond, e^x is 0 or
// infinite in double (the clamp keeps the scaling exponents in range and is monotone).
struct ExpParts {
  Dd s;
  int64_t k;
};
SURF4_ELEM_INLINE ExpParts exp_parts(double x) {
  x = x < -746.0 ? -746.0 : x;
  x = x > 711.0 ? 711.0 : x;
  const double k = round_int(x * kInvLn2);
  const Dd t = two_sum(x - k * kLn2Hi, -(k * kLn2Mid));
  const Dd r = two_sum(t.h, t.l - k * kLn2Lo);
  const double rh = r.h;
  double q = kF<13>;
  q = q * rh + kF<12>;
  q = q * rh + kF<11>;
  q = q * rh + kF<10>;
  q = q * rh + kF<9>;
  q = q * rh + kF<8>;
  q = q * rh + kF<7>;
  q = q * rh + kF<6>;
  q = q * rh + kF<5>;
  q = q * rh + kF<4>;
  q = q * rh + kF<3>;
  const Dd p = two_square(rh);
  const Dd a = fast_two_sum(1.0, rh);
  const Dd b = fast_two_sum(a.h, 0.5 * p.h);
  const double tail = (rh * p.h) * q;
  const double small = (tail + (0.5 * p.l + r.l * (1.0 + rh))) + (a.l + b.l);
  return {{b.h, small}, to_int(k)};
}

// 2^e y in two exact scalings (2^e may not be a double); only the last can round (underflow).
SURF4_ELEM_INLINE double scale2(double y, int64_t e) {
  const int64_t e1 = e >> 1;
  return (y * pow2(e1)) * pow2(e - e1);
}

// e^x rounded once (the head and tail summed, then scaled); error as at the top.
SURF4_ELEM_INLINE double exp_approx(double x) {
  const ExpParts e = exp_parts(x);
  return scale2(e.s.h + e.s.l, e.k);
}

// ---- sinh and cosh ----

// sinh and cosh of |x| from the parts of e^|x| and e^-|x| they share; sinh_dd and cosh_dd
// give double-doubles whose RN is within kElemErrUlps (for |x| >= 40 the head alone carries
// the value: the tail is 0 and the head is already rounded).
struct HalfExps {
  double m;               // |x|
  Dd plus, minus;         // e^|x|/2 and e^-|x|/2, for |x| < 40
  double big;             // e^|x|/2 rounded, for |x| >= 40
};
SURF4_ELEM_INLINE HalfExps half_exps(double x) {
  const double m = std::fabs(x);
  const ExpParts p = exp_parts(m);
  // e^-m = 2^-k / (s.h + s.l): the reciprocal of the normalised double-double (|s.l| <= u|s.h|)
  // with an exact residual (1 - t.h is exact by Sterbenz).
  const Dd s = fast_two_sum(p.s.h, p.s.l);
  const double ih = 1.0 / s.h;
  const Dd t = two_prod(ih, s.h);
  const double il = (((1.0 - t.h) - t.l) - ih * s.l) * ih;
  const int64_t k = p.k < 60 ? p.k : 60;  // below 40, k <= 58: exact scalings by 2^(+-k - 1)
  const double sp = pow2(k - 1), sn = pow2(-k - 1);
  return {m, {s.h * sp, s.l * sp}, {ih * sn, il * sn}, scale2(s.h, p.k - 1)};
}
SURF4_ELEM_INLINE Dd sinh_dd(const HalfExps& e, double x) {
  const double m = e.m, s = m * m;
  double q = kF<17>;
  q = q * s + kF<15>;
  q = q * s + kF<13>;
  q = q * s + kF<11>;
  q = q * s + kF<9>;
  q = q * s + kF<7>;
  q = q * s + kF<5>;
  q = q * s + kF<3>;
  const Dd d = fast_two_sum(e.plus.h, -e.minus.h);
  const Dd mid = {d.h, d.l + (e.plus.l - e.minus.l)};
  const Dd v = m < 0.5 ? Dd{m, m * (s * q)} : (m < 40.0 ? mid : Dd{e.big, 0.0});
  return x < 0.0 ? Dd{-v.h, -v.l} : v;
}
SURF4_ELEM_INLINE Dd cosh_dd(const HalfExps& e) {
  const Dd d = fast_two_sum(e.plus.h, e.minus.h);
  const Dd mid = {d.h, d.l + (e.plus.l + e.minus.l)};
  return e.m < 40.0 ? mid : Dd{e.big, 0.0};
}

// ---- log ----

// log(x) for 0 < x <= DBL_MAX as a double-double (see the top).
SURF4_ELEM_INLINE Dd log_dd(double x) {
  const bool sub = x < 0x1p-1022;  // subnormals are scaled into the normal range, exactly
  const double xs = sub ? x * 0x1p54 : x;
  const uint64_t bits = std::bit_cast<uint64_t>(xs);
  // The biased exponent as a double (exact), by the 2^52 trick: int64 -> double conversions
  // do not vectorise without AVX-512DQ.
  const double biased = std::bit_cast<double>((bits >> 52) | 0x4330000000000000u) - 0x1p52;
  const double m0 = std::bit_cast<double>((bits & 0x000fffffffffffffu) | 0x3ff0000000000000u);
  const bool halve = m0 > kSqrt2;
  const double m = halve ? 0.5 * m0 : m0;  // in (0.7071, 1.4143]
  const double e = biased - (sub ? 1023.0 + 54.0 : 1023.0) + (halve ? 1.0 : 0.0);
  const double f = m - 1.0;  // exact (Sterbenz)
  const Dd d = fast_two_sum(2.0, f);
  const double sh = f / d.h;
  const Dd p = two_prod(sh, d.h);
  const double sl = (((f - p.h) - p.l) - sh * d.l) / d.h;  // f - p.h is exact (Sterbenz)
  const double w = sh * sh;
  double t = 1.0 / 23;
  t = t * w + 1.0 / 21;
  t = t * w + 1.0 / 19;
  t = t * w + 1.0 / 17;
  t = t * w + 1.0 / 15;
  t = t * w + 1.0 / 13;
  t = t * w + 1.0 / 11;
  t = t * w + 1.0 / 9;
  t = t * w + 1.0 / 7;
  t = t * w + 1.0 / 5;
  t = t * w + 1.0 / 3;
  const double tail = (2.0 * sh) * (w * t);
  const Dd a = two_sum(e * kLn2Hi, 2.0 * sh);
  return {a.h, (a.l + (e * kLn2Mid + (2.0 * sl + tail))) + e * kLn2Lo};
}

// ---- sin and cos ----

// sin(x) and cos(x) together for |x| <= kTrigMaxArg (one reduction, both series), as
// double-doubles; *err receives the absolute error of the reduction, |k| kElemPerTurn.
SURF4_ELEM_INLINE void sincos_dd(double x, Dd* sin_x, Dd* cos_x, double* err) {
  const double k = round_int(x * kTwoOverPi);
  const Dd t = two_sum(x - k * kC1, -(k * kC2));
  const Dd r = two_sum(t.h, t.l - k * kC3);
  const double rh = r.h;
  const Dd p = two_square(rh);
  const double s = p.h;
  double q = -kF<17>;
  q = q * s + kF<15>;
  q = q * s - kF<13>;
  q = q * s + kF<11>;
  q = q * s - kF<9>;
  q = q * s + kF<7>;
  q = q * s - kF<5>;
  q = q * s + kF<3>;
  // q holds -S: sin r = rh - rh s q + rl (1 - s/2).
  const Dd sin_r = {rh, r.l * (1.0 - 0.5 * s) - (rh * s) * q};
  double c = kF<18>;
  c = c * s - kF<16>;
  c = c * s + kF<14>;
  c = c * s - kF<12>;
  c = c * s + kF<10>;
  c = c * s - kF<8>;
  c = c * s + kF<6>;
  c = c * s - kF<4>;
  // c holds -C: cos r = (1 - s/2) - pe/2 - s^2 c - rl rh.
  const Dd one = fast_two_sum(1.0, -0.5 * s);
  const Dd cos_r = {one.h, (-(s * s) * c - (0.5 * p.l + r.l * rh)) + one.l};
  // sin(r + k pi/2) is sin r, cos r, -sin r, -cos r for k = 0, 1, 2, 3 (mod 4); cos(x) is
  // sin(x + pi/2), one quadrant on.
  const int64_t qs = to_int(k) & 3, qc = (qs + 1) & 3;
  const Dd vs = (qs & 1) ? cos_r : sin_r, vc = (qc & 1) ? cos_r : sin_r;
  *sin_x = (qs & 2) ? Dd{-vs.h, -vs.l} : vs;
  *cos_x = (qc & 2) ? Dd{-vc.h, -vc.l} : vc;
  *err = std::fabs(k) * kElemPerTurn;
}

// ---- tan ----

// tan(x) for |x| <= kTrigMaxArg as a double-double, from sincos_dd's values (normalised by
// fast_two_sum, exactly) divided with an exact residual (two_prod; the head difference is
// exact by Sterbenz): relative error < 0.71u + 0.15u + 0.05u (the two operands' and the
// residual's) = 0.91u, so RN(h + l) is within 1.91u |y| < kTanErrUlps; *err receives the
// reduction's absolute error carried through tan' = 1 + tan^2 (with 1% to spare for the
// change of tan' over that error, at most 2^-98 |k| on an argument at least ~2^-60 from a
// multiple of pi/2).
inline constexpr int kTanSteps = 3;            // ulps the tan bounds are moved outward
inline constexpr double kTanErrUlps = 2.5;     // proven error of RN(h + l), in u |RN(h + l)|
SURF4_ELEM_INLINE Dd tan_dd(double x, double* err) {
  Dd s, c;
  double e;
  sincos_dd(x, &s, &c, &e);
  const Dd sn = fast_two_sum(s.h, s.l), cn = fast_two_sum(c.h, c.l);
  const double qh = sn.h / cn.h;
  const Dd p = two_prod(qh, cn.h);
  const double ql = (((sn.h - p.h) - p.l) + (sn.l - qh * cn.l)) / cn.h;
  *err = e * (1.0 + qh * qh) * 1.01;
  return {qh, ql};
}

}  // namespace surf4::ivl::elem
