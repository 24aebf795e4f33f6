// The rigorous interval operations: per-lane kernels, the structure-of-arrays loops over them
// (ivl::run and friends), ivl::one (the same kernels for one box) and apply_interval.
//
// Semantics beyond the obvious (natural domains: the part of an operand outside the domain is
// dropped and clip is set; an operand wholly outside gives empty):
//  - division: the hull over the non-zero part of the divisor (see div_k); [0,0] gives empty;
//  - powi: exact in sign ([-1,2]^2 = [0,4]), n = 0 gives [1,1], n < 0 is 1 / a^|n|;
//  - pow: base > 0 (and base 0 for exponents > 0); a point integer exponent is powi;
//  - sin, cos: extrema found with a rigorous enclosure of pi; |x| > 2^40 gives [-1,1];
//  - tan: the whole line (and clip) when the argument may contain a pole;
//  - atan2(y, x): [-pi, pi] when the box crosses the branch cut x < 0, y = 0; the origin
//    is outside the domain;
//  - min, max, abs, neg: exact (no rounding).
//
// Rounding. Every bound is computed in round-to-nearest and then pushed outward:
//  - exactly rounded + - (sums never underflow: a subnormal sum is exact, and a sum rounds to 0
//    only when it is 0), and sqrt: by |x|*2^-52, which is >= 1 ulp of x for normal x;
//  - exactly rounded * and / (which may underflow): by |x|*2^-52 + denorm_min;
//  - glibc results (faithful to ~2 ulps, but not directed): by exactly 8 ulps, counted on the
//    bit pattern (elem::step_down/step_up: through 0 and the subnormals, saturating at inf),
//    after 2^-1070 absolute (which only moves results below ~2^-1017: near underflow);
//  - exp, log, sinh, cosh, sin, cos of our own (interval_ops_elementary.h, where their error bounds
//    are derived; branch-free so these loops vectorise): each a double-double rounded once
//    (within 1.75 ulps), by 2 ulps, for sin and cos after adding the reduction's absolute
//    error |k|*2^-118 for k quarter turns reduced (arguments beyond 2^20 use glibc); tan, the
//    quotient of those sin and cos (within 2.5 ulps), by 3 ulps.
// Proof sketch for the lower bound d(x) = x - |x|*2^-52: for normal x in [2^e, 2^(e+1)) the
// product |x|*2^-52 >= 2^(e-52) = ulp(x) (exact, or rounded but never below the representable
// ulp), so x - |x|*2^-52 <= pred(x) exactly, and round-to-nearest is monotone, so the computed
// d(x) <= pred(x) <= the exact value that rounded to x. Upper bounds are symmetric. Results the
// sign of an operand decides (a product of non-negatives, sqrt, exp, cosh, even powers) are
// clamped back to their sign after widening, so that sqrt(x^2*y^2) is not flagged as clipped.
//
// Invariants (see canonical()): non-empty results have lo < +inf and hi > -inf (widening a
// lower bound that overflowed to +inf gives DBL_MAX, or a few ulps below it where the widening
// counts ulps), so inf - inf never arises; inf * 0 in a product of bounds is 0; every kernel
// maps an empty operand to the canonical empty interval.
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/ops/interval.h"
#include "core/ops/interval_ops_elementary.h"
#include "core/ops/interval_ops_lanes.h"

namespace surf4 {
namespace ivl {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kMax = std::numeric_limits<double>::max();
constexpr double kTiny = std::numeric_limits<double>::denorm_min();
constexpr double kUlp = 0x1p-52;        // |x| * kUlp >= 1 ulp of x
constexpr int64_t kLibmSteps = 8;       // ulps: 4x glibc's worst documented error (~2 ulps)
constexpr double kLibmAbs = 0x1p-1070;  // and 16 subnormal ulps more, for results near underflow
constexpr double kHugeArg = 0x1p40;     // beyond this, trig arguments are not reduced here

inline double min2(double a, double b) { return b < a ? b : a; }
inline double max2(double a, double b) { return a < b ? b : a; }

// Outward widening of round-to-nearest bounds (see the file comment).
inline double down_exact(double x) {
  const double m = min2(x, kMax);
  return m - std::fabs(m) * kUlp;
}
inline double up_exact(double x) {
  const double m = max2(x, -kMax);
  return m + std::fabs(m) * kUlp;
}
inline double down_uf(double x) {
  const double m = min2(x, kMax);
  return m - std::fabs(m) * kUlp - kTiny;
}
inline double up_uf(double x) {
  const double m = max2(x, -kMax);
  return m + std::fabs(m) * kUlp + kTiny;
}
inline double down_libm(double x) { return elem::step_down(x - kLibmAbs, kLibmSteps); }
inline double up_libm(double x) { return elem::step_up(x + kLibmAbs, kLibmSteps); }

inline bool is_empty(double lo, double hi) { return lo > hi; }
inline Interval empty_if(bool e, double lo, double hi) {
  return {e ? kInf : lo, e ? -kInf : hi};
}

// A product of two bounds with inf * 0 = 0 (the only NaN a product of non-NaN bounds gives):
// the bound of a factor that is exactly 0 contributes 0 whatever the other factor's bound is.
inline double mul0(double x, double y) {
  const double p = x * y;
  return p == p ? p : 0.0;
}

// ---- exact and arithmetic kernels (branch-free: these loops vectorise) ----

inline Interval neg_k(double alo, double ahi) { return {-ahi, -alo}; }

inline Interval add_k(double alo, double ahi, double blo, double bhi) {
  const bool e = is_empty(alo, ahi) | is_empty(blo, bhi);
  return empty_if(e, down_exact(alo + blo), up_exact(ahi + bhi));
}

inline Interval sub_k(double alo, double ahi, double blo, double bhi) {
  const bool e = is_empty(alo, ahi) | is_empty(blo, bhi);
  return empty_if(e, down_exact(alo - bhi), up_exact(ahi - blo));
}

inline Interval mul_k(double alo, double ahi, double blo, double bhi) {
  const bool e = is_empty(alo, ahi) | is_empty(blo, bhi);
  // A factor [0,0] makes the product exactly 0 (no underflow widening): partials through
  // variables an expression does not use stay exactly 0 in the interval Jacobian.
  const bool zero = ((alo == 0.0) & (ahi == 0.0)) | ((blo == 0.0) & (bhi == 0.0));
  const double p1 = mul0(alo, blo), p2 = mul0(alo, bhi), p3 = mul0(ahi, blo), p4 = mul0(ahi, bhi);
  double lo = down_uf(min2(min2(p1, p2), min2(p3, p4)));
  double hi = up_uf(max2(max2(p1, p2), max2(p3, p4)));
  // The operands' signs fix the product's sign: keep an underflow widening from crossing 0.
  const bool nonneg = ((alo >= 0.0) & (blo >= 0.0)) | ((ahi <= 0.0) & (bhi <= 0.0));
  const bool nonpos = ((alo >= 0.0) & (bhi <= 0.0)) | ((ahi <= 0.0) & (blo >= 0.0));
  lo = nonneg ? max2(lo, 0.0) : lo;
  hi = nonpos ? min2(hi, 0.0) : hi;
  lo = zero ? 0.0 : lo;
  hi = zero ? 0.0 : hi;
  return empty_if(e, lo, hi);
}

// |a| over a: the least and greatest magnitude.
inline double mig(double alo, double ahi) { return alo > 0.0 ? alo : (ahi < 0.0 ? -ahi : 0.0); }
inline double mag(double alo, double ahi) { return max2(-alo, ahi); }

inline Interval square_k(double alo, double ahi) {
  const double lo_m = mig(alo, ahi), hi_m = mag(alo, ahi);
  const double lo = max2(down_uf(lo_m * lo_m), 0.0);
  const double hi = hi_m == 0.0 ? 0.0 : up_uf(hi_m * hi_m);  // [0,0]^2 is exactly 0
  return empty_if(is_empty(alo, ahi), lo, hi);
}

inline Interval abs_k(double alo, double ahi) {
  return empty_if(is_empty(alo, ahi), mig(alo, ahi), mag(alo, ahi));
}

inline Interval min_k(double alo, double ahi, double blo, double bhi) {
  const bool e = is_empty(alo, ahi) | is_empty(blo, bhi);
  return empty_if(e, min2(alo, blo), min2(ahi, bhi));
}

inline Interval max_k(double alo, double ahi, double blo, double bhi) {
  const bool e = is_empty(alo, ahi) | is_empty(blo, bhi);
  return empty_if(e, max2(alo, blo), max2(ahi, bhi));
}

// Division with natural-domain semantics: the hull of a/b over the non-zero b in the divisor.
// The divisor is first made to have a positive upper bound (a/b = (-a)/(-b)); then
//  - b > 0: lo = a.lo/b.hi or a.lo/b.lo by a.lo's sign, hi likewise (no inf/inf can arise);
//  - b = [0, h]: the same formulas give the half-lines (x/+0 = +-inf);
//  - b straddles 0: the whole line, unless a = [0,0];
//  - b = [0, 0]: empty.
// clip is set whenever b contains 0.
inline Interval div_k(double alo, double ahi, double blo, double bhi, bool& clip) {
  const bool e = is_empty(alo, ahi) | is_empty(blo, bhi);
  const bool flip = bhi <= 0.0;
  const double Alo = flip ? -ahi : alo, Ahi = flip ? -alo : ahi;
  const double Blo = (flip ? -bhi : blo) + 0.0;  // + 0.0 turns -0 into +0: x/+0 has x's sign
  const double Bhi = flip ? -blo : bhi;
  const bool zero_divisor = (blo == 0.0) & (bhi == 0.0);
  const bool straddle = Blo < 0.0;
  const bool zero_num = (Alo == 0.0) & (Ahi == 0.0);
  double lo = down_uf(Alo < 0.0 ? Alo / Blo : Alo / Bhi);
  double hi = up_uf(Ahi > 0.0 ? Ahi / Blo : Ahi / Bhi);
  lo = Alo >= 0.0 ? max2(lo, 0.0) : lo;
  hi = Ahi <= 0.0 ? min2(hi, 0.0) : hi;
  lo = straddle ? (zero_num ? 0.0 : -kInf) : lo;
  hi = straddle ? (zero_num ? 0.0 : kInf) : hi;
  clip = !e & (blo <= 0.0) & (bhi >= 0.0);
  return empty_if(e | zero_divisor, lo, hi);
}

inline Interval div_k(double alo, double ahi, double blo, double bhi) {
  bool clip;
  return div_k(alo, ahi, blo, bhi, clip);
}

inline Interval sqrt_k(double alo, double ahi, bool& clip) {
  const bool e = is_empty(alo, ahi);
  clip = !e & (alo < 0.0);
  const double lo = max2(down_exact(std::sqrt(max2(alo, 0.0))), 0.0);
  const double hi = up_exact(std::sqrt(max2(ahi, 0.0)));
  return empty_if(e | (ahi < 0.0), lo, hi);
}

// ---- exp, sinh, cosh on the branch-free approximations (these loops vectorise) ----

// The bounds of an elementary result y (rounded once from a double-double, within
// kElemErrUlps of the exact value; see interval_ops_elementary.h): kElemSteps ulps outward.
[[gnu::always_inline]] inline double down_elem(double y) { return elem::step_down(y, elem::kElemSteps); }
[[gnu::always_inline]] inline double up_elem(double y) { return elem::step_up(y, elem::kElemSteps); }

[[gnu::always_inline]] inline Interval exp_k(double alo, double ahi) {
  const double lo = max2(down_elem(elem::exp_approx(alo)), 0.0);
  return empty_if(is_empty(alo, ahi), lo, up_elem(elem::exp_approx(ahi)));
}

// sinh and cosh over [alo, ahi] from the half exponentials at the two endpoints (shared when
// both are wanted: sinh_cosh_k).
[[gnu::always_inline]] inline Interval sinh_from(double alo, double ahi, const elem::HalfExps& ea,
                                                 const elem::HalfExps& eb) {
  double lo = elem::enclose_down(elem::sinh_dd(ea, alo), 0.0);
  double hi = elem::enclose_up(elem::sinh_dd(eb, ahi), 0.0);
  lo = alo >= 0.0 ? max2(lo, 0.0) : lo;  // sinh has x's sign
  hi = ahi <= 0.0 ? min2(hi, 0.0) : hi;
  return empty_if(is_empty(alo, ahi), lo, hi);
}

// cosh: 1 where the interval holds 0, else cosh of the least magnitude; cosh of the greatest
// magnitude above (mig and mag are the endpoints' magnitudes, as mig()/mag() choose them).
[[gnu::always_inline]] inline Interval cosh_from(double alo, double ahi, const elem::HalfExps& ea,
                                                 const elem::HalfExps& eb) {
  const bool straddle = (alo <= 0.0) & (ahi >= 0.0);
  const elem::Dd ca = elem::cosh_dd(ea), cb = elem::cosh_dd(eb);
  const elem::Dd at_mig = alo > 0.0 ? ca : cb;
  const elem::Dd at_mag = -alo < ahi ? cb : ca;
  const double lo = straddle ? 1.0 : max2(elem::enclose_down(at_mig, 0.0), 1.0);
  return empty_if(is_empty(alo, ahi), lo, elem::enclose_up(at_mag, 0.0));
}

[[gnu::always_inline]] inline Interval sinh_k(double alo, double ahi) {
  return sinh_from(alo, ahi, elem::half_exps(alo), elem::half_exps(ahi));
}

[[gnu::always_inline]] inline Interval cosh_k(double alo, double ahi) {
  return cosh_from(alo, ahi, elem::half_exps(alo), elem::half_exps(ahi));
}

struct IntervalPair {
  Interval first, second;
};

[[gnu::always_inline]] inline IntervalPair sinh_cosh_k(double alo, double ahi) {
  const elem::HalfExps ea = elem::half_exps(alo), eb = elem::half_exps(ahi);
  return {sinh_from(alo, ahi, ea, eb), cosh_from(alo, ahi, ea, eb)};
}

// ---- libm kernels (one lane at a time: glibc has no vector entry points we could trust) ----

// log on our own kernel (branch-free, so the loop vectorises; clip in a second pass):
// -inf below where the interval reaches 0, +inf above for an infinite upper bound.
[[gnu::always_inline]] inline Interval log_k(double alo, double ahi) {
  const bool e = is_empty(alo, ahi) | (ahi <= 0.0);
  const double xl = alo > 0.0 ? alo : 1.0, xh = ((ahi > 0.0) & (ahi < kInf)) ? ahi : 1.0;
  double lo = alo > 0.0 ? elem::enclose_down(elem::log_dd(xl), 0.0) : -kInf;
  double hi = ahi < kInf ? elem::enclose_up(elem::log_dd(xh), 0.0) : kInf;
  lo = alo >= 1.0 ? max2(lo, 0.0) : lo;  // log >= 0 on [1, inf): keeps sqrt(log(x)) unclipped
  hi = ahi <= 1.0 ? min2(hi, 0.0) : hi;
  return empty_if(e, lo, hi);
}

inline Interval log_k(double alo, double ahi, bool& clip) {
  clip = !is_empty(alo, ahi) & (alo <= 0.0);
  return log_k(alo, ahi);
}

// Monotone increasing odd functions with f(x) of x's sign: clamp to the sign and the range.
template <class F>
inline Interval odd_increasing(double alo, double ahi, F f, double range) {
  if (is_empty(alo, ahi)) return Interval::make_empty();
  double lo = max2(down_libm(f(alo)), -range), hi = min2(up_libm(f(ahi)), range);
  if (alo >= 0.0) lo = max2(lo, 0.0);
  if (ahi <= 0.0) hi = min2(hi, 0.0);
  return {lo, hi};
}

inline Interval tanh_k(double alo, double ahi) {
  return odd_increasing(alo, ahi, [](double x) { return std::tanh(x); }, 1.0);
}

inline Interval atan_k(double alo, double ahi) {
  return odd_increasing(alo, ahi, [](double x) { return std::atan(x); }, kHalfPiHi);
}

inline Interval asin_k(double alo, double ahi, bool& clip) {
  if (is_empty(alo, ahi)) return Interval::make_empty();
  clip = alo < -1.0 || ahi > 1.0;
  if (ahi < -1.0 || alo > 1.0) return Interval::make_empty();
  return odd_increasing(max2(alo, -1.0), min2(ahi, 1.0), [](double x) { return std::asin(x); },
                        kHalfPiHi);
}

inline Interval acos_k(double alo, double ahi, bool& clip) {
  if (is_empty(alo, ahi)) return Interval::make_empty();
  clip = alo < -1.0 || ahi > 1.0;
  if (ahi < -1.0 || alo > 1.0) return Interval::make_empty();
  const double lo = max2(down_libm(std::acos(min2(ahi, 1.0))), 0.0);
  const double hi = min2(up_libm(std::acos(max2(alo, -1.0))), kPiHi);
  return {lo, hi};
}

// ---- trigonometry: where are the extrema and poles? ----
// t = x / (pi/2) counts quarter turns: sin has its maxima at t = 1 (mod 4), minima at 3 (mod 4);
// cos at 0 and 2; tan has poles at odd t. [tlo, thi] is a rigorous enclosure of t over the
// argument interval, computed by outward-rounded division by [kHalfPiLo, kHalfPiHi].
struct Turns {
  double lo, hi;
};

// The neighbouring doubles of a finite q, by its bit pattern (vectorises, unlike nextafter).
[[gnu::always_inline]] inline double next_up(double q) {
  const uint64_t b = std::bit_cast<uint64_t>(q);
  const double n = std::bit_cast<double>(q > 0.0 ? b + 1 : b - 1);
  return q == 0.0 ? kTiny : n;
}
[[gnu::always_inline]] inline double next_down(double q) { return -next_up(-q); }

// x / d for d > 0, rounded down or up exactly: the residual q*d - x (one rounding in fma, so
// its sign is exact) tells on which side of x/d the nearest quotient q fell. Quotients near
// underflow, where that argument needs care, are widened by a subnormal ulp instead. Exact
// bounds matter here: sin over [0, pi] (pi the double below pi) must see t <= 2 exactly.
[[gnu::always_inline]] inline double div_down(double x, double d) {
  const double q = x / d;
  const double tiny = ((q == 0.0) & (x == 0.0)) ? 0.0 : q - kTiny;
  const double exact = std::fma(q, d, -x) > 0.0 ? next_down(q) : q;
  return std::fabs(q) < 0x1p-1000 ? tiny : exact;
}
[[gnu::always_inline]] inline double div_up(double x, double d) {
  const double q = x / d;
  const double tiny = ((q == 0.0) & (x == 0.0)) ? 0.0 : q + kTiny;
  const double exact = std::fma(q, d, -x) < 0.0 ? next_up(q) : q;
  return std::fabs(q) < 0x1p-1000 ? tiny : exact;
}

[[gnu::always_inline]] inline Turns quarter_turns(double alo, double ahi) {
  return {alo < 0.0 ? div_down(alo, kHalfPiLo) : div_down(alo, kHalfPiHi),
          ahi > 0.0 ? div_up(ahi, kHalfPiLo) : div_up(ahi, kHalfPiHi)};
}

// floor and ceil for |x| < 2^51 by the rounding constant (std::floor/ceil do not vectorise).
inline double floor_int(double x) {
  const double r = elem::round_int(x);
  return r > x ? r - 1.0 : r;
}
inline double ceil_int(double x) {
  const double r = elem::round_int(x);
  return r < x ? r + 1.0 : r;
}

// Whether some integer m = r (mod period) may lie in [t.lo, t.hi]. The rounding of t.lo - r
// can only lower the candidate m0 (the multiples of period are representable, rounding is
// monotone), so a false answer is certain; |t| < 2^40 keeps every integer here exact.
[[gnu::always_inline]] inline bool may_contain(Turns t, double r, double period) {
  const double m0 = period * ceil_int((t.lo - r) / period) + r;
  return m0 <= t.hi;
}

// Whether [t.lo, t.hi] lies within [base, base + len] for some base = r (mod period): the
// candidate base from a rounded floor is checked against t.lo exactly before it is trusted.
[[gnu::always_inline]] inline bool within(Turns t, double r, double len, double period) {
  double base = period * floor_int((t.lo - r) / period) + r;
  base = base > t.lo ? base - period : base;
  return (base <= t.lo) & (t.hi <= base + len);
}

inline bool huge_arg(double alo, double ahi) {
  return !(std::fabs(alo) <= kHugeArg && std::fabs(ahi) <= kHugeArg);
}

// sin and cos share this: max_r/min_r are the residues (mod 4) of the maxima and minima,
// pos_r the residue at which a half turn of non-negative values begins.
template <class F>
inline Interval periodic_k(double alo, double ahi, F f, double max_r, double min_r,
                           double pos_r) {
  if (is_empty(alo, ahi)) return Interval::make_empty();
  if (huge_arg(alo, ahi)) return {-1.0, 1.0};
  const Turns t = quarter_turns(alo, ahi);
  const double fa = f(alo), fb = f(ahi);
  double hi = may_contain(t, max_r, 4.0) ? 1.0 : min2(up_libm(max2(fa, fb)), 1.0);
  double lo = may_contain(t, min_r, 4.0) ? -1.0 : max2(down_libm(min2(fa, fb)), -1.0);
  if (within(t, pos_r, 2.0, 4.0)) lo = max2(lo, 0.0);
  if (within(t, pos_r + 2.0, 2.0, 4.0)) hi = min2(hi, 0.0);
  return {lo, hi};
}

inline Interval sin_glibc(double alo, double ahi) {
  return periodic_k(alo, ahi, [](double x) { return std::sin(x); }, 1.0, 3.0, 0.0);
}

inline Interval cos_glibc(double alo, double ahi) {
  return periodic_k(alo, ahi, [](double x) { return std::cos(x); }, 0.0, 2.0, -1.0);
}

// Arguments the branch-free sin and cos reduce; other lanes are redone by the glibc kernels.
inline bool trig_reducible(double alo, double ahi) {
  return std::fabs(alo) <= elem::kTrigMaxArg && std::fabs(ahi) <= elem::kTrigMaxArg;
}

// periodic_k's logic, branch-free, on enclosures [la, ua] and [lb, ub] of sin (Cos = false)
// or cos at the two endpoints.
template <bool Cos>
[[gnu::always_inline]] inline Interval trig_from(double alo, double ahi, Turns t, double la,
                                                 double ua, double lb, double ub) {
  constexpr double max_r = Cos ? 0.0 : 1.0, min_r = Cos ? 2.0 : 3.0, pos_r = Cos ? -1.0 : 0.0;
  double hi = may_contain(t, max_r, 4.0) ? 1.0 : min2(max2(ua, ub), 1.0);
  double lo = may_contain(t, min_r, 4.0) ? -1.0 : max2(min2(la, lb), -1.0);
  lo = within(t, pos_r, 2.0, 4.0) ? max2(lo, 0.0) : lo;
  hi = within(t, pos_r + 2.0, 2.0, 4.0) ? min2(hi, 0.0) : hi;
  return empty_if(is_empty(alo, ahi), lo, hi);
}

// The reduction shared by sin and cos over one interval (valid for reducible arguments;
// clamped both ways, since empty lanes have infinite bounds: lanes outside are redone anyway):
// the enclosures of sin and cos at both endpoints, the reduction's absolute error included.
struct TrigEnds {
  Turns t;
  double sa_lo, sa_hi, ca_lo, ca_hi, sb_lo, sb_hi, cb_lo, cb_hi;
};

[[gnu::always_inline]] inline TrigEnds trig_ends(double alo, double ahi) {
  constexpr double m = elem::kTrigMaxArg;
  const double xa = min2(max2(alo, -m), m), xb = min2(max2(ahi, -m), m);
  TrigEnds e;
  e.t = quarter_turns(xa, xb);
  elem::Dd sa, ca, sb, cb;
  double ea, eb;
  elem::sincos_dd(xa, &sa, &ca, &ea);
  elem::sincos_dd(xb, &sb, &cb, &eb);
  e.sa_lo = elem::enclose_down(sa, ea), e.sa_hi = elem::enclose_up(sa, ea);
  e.ca_lo = elem::enclose_down(ca, ea), e.ca_hi = elem::enclose_up(ca, ea);
  e.sb_lo = elem::enclose_down(sb, eb), e.sb_hi = elem::enclose_up(sb, eb);
  e.cb_lo = elem::enclose_down(cb, eb), e.cb_hi = elem::enclose_up(cb, eb);
  return e;
}

template <bool Cos>
[[gnu::always_inline]] inline Interval trig_k(double alo, double ahi) {
  const TrigEnds e = trig_ends(alo, ahi);
  return Cos ? trig_from<true>(alo, ahi, e.t, e.ca_lo, e.ca_hi, e.cb_lo, e.cb_hi)
             : trig_from<false>(alo, ahi, e.t, e.sa_lo, e.sa_hi, e.sb_lo, e.sb_hi);
}

[[gnu::always_inline]] inline IntervalPair sin_cos_k(double alo, double ahi) {
  const TrigEnds e = trig_ends(alo, ahi);
  return {trig_from<false>(alo, ahi, e.t, e.sa_lo, e.sa_hi, e.sb_lo, e.sb_hi),
          trig_from<true>(alo, ahi, e.t, e.ca_lo, e.ca_hi, e.cb_lo, e.cb_hi)};
}

template <bool Cos>
void trig_lanes(int count, const Rows& rw);

// Bounds of tan at one argument off the poles: our kernel for |x| <= 2^20 (3 ulps out, the
// reduction's error included; see interval_ops_elementary.h), glibc's beyond.
inline double tan_down(double x) {
  if (!(std::fabs(x) <= elem::kTrigMaxArg)) return down_libm(std::tan(x));
  double err;
  const elem::Dd v = elem::tan_dd(x, &err);
  return elem::step_down(v.h + (v.l - err), elem::kTanSteps);
}
inline double tan_up(double x) {
  if (!(std::fabs(x) <= elem::kTrigMaxArg)) return up_libm(std::tan(x));
  double err;
  const elem::Dd v = elem::tan_dd(x, &err);
  return elem::step_up(v.h + (v.l + err), elem::kTanSteps);
}

// tan: the whole line (and clip) when the argument may contain a pole, else monotone.
inline Interval tan_k(double alo, double ahi, bool& clip) {
  if (is_empty(alo, ahi)) return Interval::make_empty();
  if (huge_arg(alo, ahi)) {
    clip = true;
    return Interval::whole();
  }
  const Turns t = quarter_turns(alo, ahi);
  if (may_contain(t, 1.0, 2.0)) {
    clip = true;
    return Interval::whole();
  }
  double lo = tan_down(alo), hi = tan_up(ahi);
  if (within(t, 0.0, 1.0, 2.0)) lo = max2(lo, 0.0);
  if (within(t, 1.0, 1.0, 2.0)) hi = min2(hi, 0.0);
  return {lo, hi};
}

// atan2(y, x) over the box y x x. The angle is continuous on a box that does not meet the
// branch cut {x < 0, y = 0} (approached from y >= 0, where atan2 = pi) nor contain the origin,
// and its extremes are then at corners. A box crossing the cut (x.lo < 0, y.lo < 0 <= y.hi)
// gives [-pi, pi]. The origin is outside the domain (clip): as a corner it is skipped (the
// adjacent corners bound the angles of the edges leaving it); alone, the result is empty.
inline Interval atan2_k(double ylo, double yhi, double xlo, double xhi, bool& clip) {
  if (is_empty(ylo, yhi) || is_empty(xlo, xhi)) return Interval::make_empty();
  clip = ylo <= 0.0 && 0.0 <= yhi && xlo <= 0.0 && 0.0 <= xhi;
  if (xlo < 0.0 && ylo < 0.0 && 0.0 <= yhi) return {-kPiHi, kPiHi};
  double lo = kInf, hi = -kInf;
  const double ys[2] = {ylo + 0.0, yhi + 0.0}, xs[2] = {xlo + 0.0, xhi + 0.0};
  for (double y : ys) {
    for (double x : xs) {
      if (y == 0.0 && x == 0.0) continue;
      const double v = std::atan2(y, x);
      lo = min2(lo, v);
      hi = max2(hi, v);
    }
  }
  if (lo > hi) return Interval::make_empty();  // the box is the origin
  lo = max2(down_libm(lo), -kPiHi);
  hi = min2(up_libm(hi), kPiHi);
  if (ylo >= 0.0) lo = max2(lo, 0.0);
  if (yhi <= 0.0 && xlo >= 0.0) hi = min2(hi, 0.0);
  return {lo, hi};
}

// ---- integer powers ----
// x^m for x >= 0 by repeated squaring, every product widened in the lane's direction d
// (+1: an upper bound, -1: a lower bound). Lanes run in lockstep, so the loops vectorise.
inline double mul_dir(double p, double q, double d) {
  const double t = p * q;
  const double m = d < 0.0 ? min2(t, kMax) : t;
  const double r = max2(m + d * (std::fabs(m) * kUlp + kTiny), 0.0);
  return ((p == 0.0) | (q == 0.0)) ? 0.0 : r;  // 0^m is exactly 0: [0,0]^-3 stays empty
}

void pow_chain(uint32_t m, int len, double* __restrict x, const double* __restrict d,
               double* __restrict r) {
  bool have = false;
  for (;;) {
    if (m & 1u) {
      if (!have) {
        for (int i = 0; i < len; ++i) r[i] = x[i];
        have = true;
      } else {
        for (int i = 0; i < len; ++i) r[i] = mul_dir(r[i], x[i], d[i]);
      }
    }
    m >>= 1;
    if (m == 0) break;
    for (int i = 0; i < len; ++i) x[i] = mul_dir(x[i], x[i], d[i]);
  }
}

constexpr int kChunk = 256;

// a^n for |n| >= 2. Each bound is sign * |bound|^m, rounded in the direction that bound needs:
// even m: lo = mig^m (down), hi = mag^m (up); odd m (monotone): the bound's own magnitude,
// rounded up when the bound is negative. Negative n: 1 / a^|n| with division's semantics.
void powi_lanes(int32_t n, int count, const Rows& rw, uint8_t* clip) {
  const uint32_t m = n < 0 ? 0u - static_cast<uint32_t>(n) : static_cast<uint32_t>(n);
  const bool odd = (m & 1u) != 0;
  for (int base = 0; base < count; base += kChunk) {
    const int c = count - base < kChunk ? count - base : kChunk;
    const double* __restrict alo = rw.alo + base;
    const double* __restrict ahi = rw.ahi + base;
    double* __restrict olo = rw.olo + base;
    double* __restrict ohi = rw.ohi + base;
    double x[2 * kChunk], d[2 * kChunk], r[2 * kChunk];
    for (int i = 0; i < c; ++i) {
      const double l = alo[i], h = ahi[i];
      x[i] = odd ? std::fabs(l) : mig(l, h);
      d[i] = odd ? (l >= 0.0 ? -1.0 : 1.0) : -1.0;
      x[c + i] = odd ? std::fabs(h) : mag(l, h);
      d[c + i] = odd ? (h >= 0.0 ? 1.0 : -1.0) : 1.0;
    }
    pow_chain(m, 2 * c, x, d, r);
    for (int i = 0; i < c; ++i) {
      const double l = alo[i], h = ahi[i];
      const double lo = odd && l < 0.0 ? -r[i] : r[i];
      const double hi = odd && h < 0.0 ? -r[c + i] : r[c + i];
      const Interval v = empty_if(is_empty(l, h), lo, hi);
      olo[i] = v.lo;
      ohi[i] = v.hi;
    }
    if (n < 0) {
      for (int i = 0; i < c; ++i) {
        bool cl = false;
        const Interval v = div_k(1.0, 1.0, olo[i], ohi[i], cl);
        olo[i] = v.lo;
        ohi[i] = v.hi;
        if (cl) clip[base + i] = 1;
      }
    }
  }
}

inline Interval powi0_k(double alo, double ahi) { return empty_if(is_empty(alo, ahi), 1.0, 1.0); }

// The PowInt opcode for one lane (run() dispatches n = 0, 1, 2 the same way).
inline Interval powi_one(int32_t n, double alo, double ahi, bool& clip) {
  if (n == 0) return powi0_k(alo, ahi);
  if (n == 1) return {alo, ahi};
  if (n == 2) return square_k(alo, ahi);
  double olo, ohi;
  uint8_t c = 0;
  powi_lanes(n, 1, Rows{&alo, &ahi, nullptr, nullptr, &olo, &ohi}, &c);
  clip = c != 0;
  return {olo, ohi};
}

// Real power a^b = exp(b log a) on its natural domain a > 0 (and a = 0 for b > 0); the part
// of a below 0 is dropped. b log a is bilinear in (b, log a), so the extremes over the box are
// at its corners (pow's limits at a = 0 or infinite b included). A point integer exponent
// keeps the integer power's meaning, negative bases included: pow(-2, 3) = -8.
inline Interval pow_k(double alo, double ahi, double blo, double bhi, bool& clip) {
  if (is_empty(alo, ahi) || is_empty(blo, bhi)) return Interval::make_empty();
  if (blo == bhi && std::fabs(blo) <= 2147483647.0 && blo == std::floor(blo))
    return powi_one(static_cast<int32_t>(blo), alo, ahi, clip);
  clip = alo < 0.0 || (alo <= 0.0 && blo <= 0.0);
  if (ahi < 0.0 || (ahi == 0.0 && bhi <= 0.0)) return Interval::make_empty();
  if (ahi == 0.0) return {0.0, 0.0};  // 0^b for the b > 0 part
  // The base's part >= 0 starts at +0 even when alo is -0: pow(-0, y) is -inf for a negative
  // odd integer y (and -0 for a positive odd one), which would drop the corner's +inf (0).
  const double al = alo > 0.0 ? alo : 0.0;
  const double c1 = std::pow(al, blo), c2 = std::pow(al, bhi);
  const double c3 = std::pow(ahi, blo), c4 = std::pow(ahi, bhi);
  const double lo = max2(down_libm(min2(min2(c1, c2), min2(c3, c4))), 0.0);
  const double hi = up_libm(max2(max2(c1, c2), max2(c3, c4)));
  return {lo, hi};
}

// ---- loops ----

// The loops must inline their kernel to vectorise: flatten makes GCC do so however large the
// kernel (the double-double elementary ones are past its heuristics' limits), and those are
// passed as lambdas, since a function pointer may leave the kernel out of line regardless.
template <class K>
[[gnu::flatten]] inline void unary_loop(int count, const Rows& rw, K k) {
  const double* __restrict alo = rw.alo;
  const double* __restrict ahi = rw.ahi;
  double* __restrict olo = rw.olo;
  double* __restrict ohi = rw.ohi;
  for (int i = 0; i < count; ++i) {
    const Interval v = k(alo[i], ahi[i]);
    olo[i] = v.lo;
    ohi[i] = v.hi;
  }
}

template <class K>
inline void binary_loop(int count, const Rows& rw, K k) {
  const double* __restrict alo = rw.alo;
  const double* __restrict ahi = rw.ahi;
  const double* __restrict blo = rw.blo;
  const double* __restrict bhi = rw.bhi;
  double* __restrict olo = rw.olo;
  double* __restrict ohi = rw.ohi;
  for (int i = 0; i < count; ++i) {
    const Interval v = k(alo[i], ahi[i], blo[i], bhi[i]);
    olo[i] = v.lo;
    ohi[i] = v.hi;
  }
}

// Kernels with a clip output; these loops are not expected to vectorise.
template <class K>
inline void unary_clip_loop(int count, const Rows& rw, uint8_t* clip, K k) {
  for (int i = 0; i < count; ++i) {
    bool c = false;
    const Interval v = k(rw.alo[i], rw.ahi[i], c);
    rw.olo[i] = v.lo;
    rw.ohi[i] = v.hi;
    if (c) clip[i] = 1;
  }
}

template <class K>
inline void binary_clip_loop(int count, const Rows& rw, uint8_t* clip, K k) {
  for (int i = 0; i < count; ++i) {
    bool c = false;
    const Interval v = k(rw.alo[i], rw.ahi[i], rw.blo[i], rw.bhi[i], c);
    rw.olo[i] = v.lo;
    rw.ohi[i] = v.hi;
    if (c) clip[i] = 1;
  }
}

// Vectorised over all lanes, then the few lanes beyond the reducible range redone by glibc.
template <bool Cos>
void trig_lanes(int count, const Rows& rw) {
  unary_loop(count, rw, [](double alo, double ahi) { return trig_k<Cos>(alo, ahi); });
  for (int i = 0; i < count; ++i) {
    const double alo = rw.alo[i], ahi = rw.ahi[i];
    if (trig_reducible(alo, ahi) || is_empty(alo, ahi)) continue;
    const Interval v = Cos ? cos_glibc(alo, ahi) : sin_glibc(alo, ahi);
    rw.olo[i] = v.lo;
    rw.ohi[i] = v.hi;
  }
}

template <bool Cos>
Interval trig_one(double alo, double ahi) {
  if (trig_reducible(alo, ahi) || is_empty(alo, ahi)) return trig_k<Cos>(alo, ahi);
  return Cos ? cos_glibc(alo, ahi) : sin_glibc(alo, ahi);
}

// sin and cos (sinh and cosh) of one operand together: the same bits as the two separately.
template <class K>
[[gnu::flatten]] inline void pair_loop(int count, const Rows& rw, double* __restrict lo2, double* __restrict hi2, K k) {
  const double* __restrict alo = rw.alo;
  const double* __restrict ahi = rw.ahi;
  double* __restrict olo = rw.olo;
  double* __restrict ohi = rw.ohi;
  for (int i = 0; i < count; ++i) {
    const IntervalPair v = k(alo[i], ahi[i]);
    olo[i] = v.first.lo;
    ohi[i] = v.first.hi;
    lo2[i] = v.second.lo;
    hi2[i] = v.second.hi;
  }
}

void copy(int count, const Rows& rw) {
  std::memcpy(rw.olo, rw.alo, sizeof(double) * count);
  std::memcpy(rw.ohi, rw.ahi, sizeof(double) * count);
}

}  // namespace

void neg(int count, const Rows& r) { unary_loop(count, r, neg_k); }
void add(int count, const Rows& r) { binary_loop(count, r, add_k); }
void sub(int count, const Rows& r) { binary_loop(count, r, sub_k); }
void mul(int count, const Rows& r) { binary_loop(count, r, mul_k); }
void square(int count, const Rows& r) { unary_loop(count, r, square_k); }
void div(int count, const Rows& r) {
  binary_loop(count, r, [](double alo, double ahi, double blo, double bhi) {
    return div_k(alo, ahi, blo, bhi);
  });
}

void run(Opcode op, int32_t imm, int count, const Rows& r, uint8_t* clip) {
  switch (op) {
    case Opcode::Const:
    case Opcode::Var: return copy(count, r);
    case Opcode::Neg: return neg(count, r);
    case Opcode::Add: return add(count, r);
    case Opcode::Sub: return sub(count, r);
    case Opcode::Mul: return mul(count, r);
    case Opcode::Div:  // the quotients vectorise; div_k's clip condition in a second pass
      div(count, r);
      for (int i = 0; i < count; ++i) {
        const bool e = is_empty(r.alo[i], r.ahi[i]) | is_empty(r.blo[i], r.bhi[i]);
        clip[i] |= !e & (r.blo[i] <= 0.0) & (r.bhi[i] >= 0.0);
      }
      return;
    case Opcode::Square: return square(count, r);
    case Opcode::PowInt:
      if (imm == 0) return unary_loop(count, r, powi0_k);
      if (imm == 1) return copy(count, r);
      if (imm == 2) return square(count, r);
      return powi_lanes(imm, count, r, clip);
    case Opcode::Pow: return binary_clip_loop(count, r, clip, pow_k);
    case Opcode::Sqrt:  // likewise
      unary_loop(count, r, [](double alo, double ahi) {
        bool c;
        return sqrt_k(alo, ahi, c);
      });
      for (int i = 0; i < count; ++i) clip[i] |= !is_empty(r.alo[i], r.ahi[i]) & (r.alo[i] < 0.0);
      return;
    case Opcode::Exp: return unary_loop(count, r, [](double alo, double ahi) { return exp_k(alo, ahi); });
    case Opcode::Log:  // likewise
      unary_loop(count, r, [](double alo, double ahi) { return log_k(alo, ahi); });
      for (int i = 0; i < count; ++i) clip[i] |= !is_empty(r.alo[i], r.ahi[i]) & (r.alo[i] <= 0.0);
      return;
    case Opcode::Sin: return trig_lanes<false>(count, r);
    case Opcode::Cos: return trig_lanes<true>(count, r);
    case Opcode::Tan: return unary_clip_loop(count, r, clip, tan_k);
    case Opcode::Sinh: return unary_loop(count, r, [](double alo, double ahi) { return sinh_k(alo, ahi); });
    case Opcode::Cosh: return unary_loop(count, r, [](double alo, double ahi) { return cosh_k(alo, ahi); });
    case Opcode::Tanh: return unary_loop(count, r, tanh_k);
    case Opcode::Asin: return unary_clip_loop(count, r, clip, asin_k);
    case Opcode::Acos: return unary_clip_loop(count, r, clip, acos_k);
    case Opcode::Atan: return unary_loop(count, r, atan_k);
    case Opcode::Atan2: return binary_clip_loop(count, r, clip, atan2_k);
    case Opcode::Abs: return unary_loop(count, r, abs_k);
    case Opcode::Min: return binary_loop(count, r, min_k);
    case Opcode::Max: return binary_loop(count, r, max_k);
  }
}

// The same kernels as run(), one box, without the loops (the single-box evaluator's path).
Interval one(Opcode op, int32_t imm, Interval a, Interval b, bool& clipped) {
  const double al = a.lo, ah = a.hi, bl = b.lo, bh = b.hi;
  bool c = false;
  Interval v;
  switch (op) {
    case Opcode::Const:
    case Opcode::Var: v = a; break;
    case Opcode::Neg: v = neg_k(al, ah); break;
    case Opcode::Add: v = add_k(al, ah, bl, bh); break;
    case Opcode::Sub: v = sub_k(al, ah, bl, bh); break;
    case Opcode::Mul: v = mul_k(al, ah, bl, bh); break;
    case Opcode::Div: v = div_k(al, ah, bl, bh, c); break;
    case Opcode::Square: v = square_k(al, ah); break;
    case Opcode::PowInt: v = powi_one(imm, al, ah, c); break;
    case Opcode::Pow: v = pow_k(al, ah, bl, bh, c); break;
    case Opcode::Sqrt: v = sqrt_k(al, ah, c); break;
    case Opcode::Exp: v = exp_k(al, ah); break;
    case Opcode::Log: v = log_k(al, ah, c); break;
    case Opcode::Sin: v = trig_one<false>(al, ah); break;
    case Opcode::Cos: v = trig_one<true>(al, ah); break;
    case Opcode::Tan: v = tan_k(al, ah, c); break;
    case Opcode::Sinh: v = sinh_k(al, ah); break;
    case Opcode::Cosh: v = cosh_k(al, ah); break;
    case Opcode::Tanh: v = tanh_k(al, ah); break;
    case Opcode::Asin: v = asin_k(al, ah, c); break;
    case Opcode::Acos: v = acos_k(al, ah, c); break;
    case Opcode::Atan: v = atan_k(al, ah); break;
    case Opcode::Atan2: v = atan2_k(al, ah, bl, bh, c); break;
    case Opcode::Abs: v = abs_k(al, ah); break;
    case Opcode::Min: v = min_k(al, ah, bl, bh); break;
    case Opcode::Max: v = max_k(al, ah, bl, bh); break;
  }
  if (c) clipped = true;
  return v;
}

void pair(Opcode op, int count, const Rows& r, double* lo2, double* hi2) {
  // Lambdas, not function pointers: the kernels must inline into the loops to vectorise.
  if (op == Opcode::Sinh)
    return pair_loop(count, r, lo2, hi2, [](double alo, double ahi) { return sinh_cosh_k(alo, ahi); });
  pair_loop(count, r, lo2, hi2, [](double alo, double ahi) { return sin_cos_k(alo, ahi); });
  for (int i = 0; i < count; ++i) {  // lanes beyond the reducible range, as in trig_lanes
    const double alo = r.alo[i], ahi = r.ahi[i];
    if (trig_reducible(alo, ahi) || is_empty(alo, ahi)) continue;
    const Interval s = sin_glibc(alo, ahi), c = cos_glibc(alo, ahi);
    r.olo[i] = s.lo;
    r.ohi[i] = s.hi;
    lo2[i] = c.lo;
    hi2[i] = c.hi;
  }
}

void pair_one(Opcode op, Interval a, Interval& first, Interval& second) {
  IntervalPair v;
  if (op == Opcode::Sinh) {
    v = sinh_cosh_k(a.lo, a.hi);
  } else if (trig_reducible(a.lo, a.hi) || is_empty(a.lo, a.hi)) {
    v = sin_cos_k(a.lo, a.hi);
  } else {
    v = {sin_glibc(a.lo, a.hi), cos_glibc(a.lo, a.hi)};
  }
  first = v.first;
  second = v.second;
}

}  // namespace ivl

Interval apply_interval(Opcode op, Interval a, Interval b, int32_t imm, bool& clipped) {
  return ivl::one(op, imm, canonical(a), canonical(b), clipped);
}

}  // namespace surf4
