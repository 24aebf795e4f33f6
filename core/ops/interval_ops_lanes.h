// Structure-of-arrays kernels behind every interval operation: out[i] = op(a[i], b[i]) for
// i < count. apply_interval (count 1), the batched evaluators and the interval Jacobian all run
// these same loops, so single-box and batched results agree bit for bit. Private to core/ops
// and core/eval (the evaluators' loops call them directly).
#pragma once

#include <cstdint>
#include <vector>

#include "core/ops/interval.h"
#include "core/ops/opcode.h"

namespace surf4::ivl {

// Rigorous enclosures of pi and pi/2 (the two doubles either side of the exact value).
inline constexpr double kPiLo = 0x1.921fb54442d18p+1;
inline constexpr double kPiHi = 0x1.921fb54442d19p+1;
inline constexpr double kHalfPiLo = 0x1.921fb54442d18p+0;
inline constexpr double kHalfPiHi = 0x1.921fb54442d19p+0;

// Operands (a, b) and result rows. Operand rows may alias each other, never the result or
// clip. b is ignored by unary ops. clip[i] is set to 1 (never cleared) when box i clipped.
struct Rows {
  const double* alo;
  const double* ahi;
  const double* blo;
  const double* bhi;
  double* olo;
  double* ohi;
};

// Any opcode (Const and Var copy a). imm is PowInt's exponent.
void run(Opcode op, int32_t imm, int count, const Rows& r, uint8_t* clip);

// run() for one box, straight to the per-lane kernels (the same ones run()'s loops call, so
// the results are the same bits). Operands must be canonical; sets clipped (never clears it).
Interval one(Opcode op, int32_t imm, Interval a, Interval b, bool& clipped);

// sin and cos (op = Sin) or sinh and cosh (op = Sinh) of the same operand in one pass: the
// first into r.olo/r.ohi, the second into lo2/hi2; the same bits as run() of each alone.
void pair(Opcode op, int count, const Rows& r, double* lo2, double* hi2);
void pair_one(Opcode op, Interval a, Interval& first, Interval& second);

// For a fused step: pair()'s op, and which of the two clauses gives its first output.
inline Opcode pair_kind(Opcode op) {
  return op == Opcode::Sin || op == Opcode::Cos ? Opcode::Sin : Opcode::Sinh;
}
inline bool gives_first(Opcode op) { return op == Opcode::Sin || op == Opcode::Sinh; }

// The arithmetic the interval Jacobian composes its chain rules from (no clip output; div
// drops its clip flag: the value pass reports domain trouble already).
void neg(int count, const Rows& r);
void add(int count, const Rows& r);
void sub(int count, const Rows& r);
void mul(int count, const Rows& r);
void div(int count, const Rows& r);
void square(int count, const Rows& r);

}  // namespace surf4::ivl
