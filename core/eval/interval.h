// The interval type of surf4: closed intervals [lo, hi] with double endpoints, and the
// rigorous scalar operations on them (outward-rounded, natural-domain semantics).
#pragma once

#include <cstdint>

#include "core/expr/opcode.h"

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
// is DBL_MAX, not +inf), and the empty interval is exactly make_empty(). canonical() maps any
// pair of doubles onto that form: NaN bounds, lo > hi, [inf, inf] and [-inf, -inf] (which
// hold no real number) become empty; valid intervals are returned unchanged.
constexpr Interval canonical(Interval a) {
  const bool valid = a.lo <= a.hi && a.lo < __builtin_inf() && a.hi > -__builtin_inf();
  return valid ? a : Interval::make_empty();
}

// Rigorous enclosure of op(a, b) (b ignored by unary ops; imm is PowInt's exponent).
// Operands are passed through canonical() first. Division by an interval containing 0 sets
// `clipped` and returns the hull of the quotients over the non-zero part of the divisor
// ([1,2]/[0,3] = [1/3, inf], [1,2]/[-1,3] = whole line); a divisor [0,0] gives empty.
// Const and Var return a unchanged. See interval_ops.cpp for each operation's semantics.
// Never returns a NaN bound. Sets `clipped` when part of an operand lay outside the op's
// natural domain (sqrt/log of negatives, asin/acos outside [-1,1], ...) and was dropped.
// An operand entirely outside the domain gives the empty interval (lo = +inf, hi = -inf),
// which contains nothing; every operation on an empty operand returns empty.
Interval apply_interval(Opcode op, Interval a, Interval b, int32_t imm, bool& clipped);

}  // namespace surf4
