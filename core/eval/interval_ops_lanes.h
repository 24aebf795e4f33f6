// Structure-of-arrays kernels behind every interval operation: out[i] = op(a[i], b[i]) for
// i < count. apply_interval (count 1), the batched evaluators and the interval Jacobian all run
// these same loops, so single-box and batched results agree bit for bit. Private to core/eval.
#pragma once

#include <cstdint>
#include <vector>

#include "core/eval/interval.h"
#include "core/expr/opcode.h"
#include "core/expr/tape.h"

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

// Such pairs in a tape: fused[i] = j when clause i and the later clause j are sin and cos
// (sinh and cosh) of the same slot, both to be run at i; kFusedLater for such a j; kAlone
// otherwise. Evaluating a later clause early is safe: its operand exists already and its
// slot is only read after it.
inline constexpr int32_t kAlone = -1, kFusedLater = -2;
std::vector<int32_t> fused_plan(const Tape& tape);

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

// Throws std::invalid_argument unless every clause writes its own slot from earlier slots,
// no clause is Const or Var, and every output names a slot. The evaluators call it once.
void validate_tape(const Tape& tape);

// The opcode a clause is evaluated with: x*x (both operands the same slot) is a square,
// which is exact in sign ([-1,2]*[-1,2] = [-2,4] but [-1,2]^2 = [0,4]).
inline Opcode effective_op(const Clause& c) {
  return (c.op == Opcode::Mul && c.a == c.b) ? Opcode::Square : c.op;
}

}  // namespace surf4::ivl
