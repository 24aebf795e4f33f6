// The interval type of surf4: closed intervals [lo, hi] with double endpoints, and the
// rigorous scalar operations on them (outward-rounded, natural-domain semantics).
#pragma once

#include <cstdint>

#include "core/ops/opcode.h"

namespace surf4 {

struct Interval {
  double lo = 0.0, hi = 0.0;

  constexpr Interval() = default;
  constexpr Interval(double v) : lo(v), hi(v) {}  // NOLINT: a point is an interval
  constexpr Interval(double l, double h) : lo(l), hi(h) {}

  constexpr bool contains(double v) const { return lo <= v && v <= hi; }
  constexpr bool contains_zero() const { return lo <= 0.0 && 0.0 <= hi; }
  constexpr double width() const { return hi - lo; }
  constexpr bool empty() const { return lo > hi; }
  static constexpr Interval make_empty() { return {__builtin_inf(), -__builtin_inf()}; }
  static constexpr Interval whole() { return {-__builtin_inf(), __builtin_inf()}; }
};

// Invariants every interval produced by surf4 keeps, so that no later bound computation can
// meet inf - inf: a non-empty interval has lo < +inf and hi > -inf (an overflowed lower bound
// is DBL_MAX or a few ulps below, never +inf), and the empty interval is exactly make_empty(). canonical() maps any
// pair of doubles onto that form: NaN bounds, lo > hi, [inf, inf] and [-inf, -inf] (which
// hold no real number) become empty; valid intervals are returned unchanged.
constexpr Interval canonical(Interval a) {
  const bool valid = a.lo <= a.hi && a.lo < __builtin_inf() && a.hi > -__builtin_inf();
  return valid ? a : Interval::make_empty();
}

// Rigorous enclosure of op(a, b) (b ignored by unary ops; imm is PowInt's exponent), after
// passing both operands through canonical(). Never returns a NaN bound.
// Natural-domain semantics: when part of an operand lies outside the op's domain (sqrt/log of
// negatives, asin/acos outside [-1,1], a divisor or a negative power's base containing 0, a
// tan pole, pow's negative bases, atan2 at the origin) that part is dropped and `clipped` is
// set; an operand entirely outside gives the empty interval, which contains nothing and which
// every operation maps to empty. Division by an interval containing 0 is the hull over the
// divisor's non-zero part: [1,2]/[0,3] = [1/3, inf], [1,2]/[-1,3] = the whole line, and a
// divisor [0,0] gives empty. `clipped` is only ever set, never cleared.
// Const and Var return a. interval_ops.cpp lists each operation's semantics.
Interval apply_interval(Opcode op, Interval a, Interval b, int32_t imm, bool& clipped);

}  // namespace surf4
