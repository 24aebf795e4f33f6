// The tape-level half of the interval evaluators' plan: which clauses run fused (sin with cos,
// sinh with cosh of one operand), the check every evaluator makes of a tape, and the opcode a
// clause is evaluated with. The operations themselves are core/ops/interval_ops_lanes.h.
#pragma once

#include <cstdint>
#include <vector>

#include "core/expr/tape.h"
#include "core/ops/interval_ops_lanes.h"

namespace surf4::ivl {

// Such pairs in a tape: fused[i] = j when clause i and the later clause j are sin and cos
// (sinh and cosh) of the same slot, both to be run at i; kFusedLater for such a j; kAlone
// otherwise. Evaluating a later clause early is safe: its operand exists already and its
// slot is only read after it.
inline constexpr int32_t kAlone = -1, kFusedLater = -2;
std::vector<int32_t> fused_plan(const Tape& tape);

// Throws std::invalid_argument unless every clause writes its own slot from earlier slots,
// no clause is Const or Var, and every output names a slot. The evaluators call it once.
void validate_tape(const Tape& tape);

// The opcode a clause is evaluated with: x*x (both operands the same slot) is a square,
// which is exact in sign ([-1,2]*[-1,2] = [-2,4] but [-1,2]^2 = [0,4]).
inline Opcode effective_op(const Clause& c) {
  return (c.op == Opcode::Mul && c.a == c.b) ? Opcode::Square : c.op;
}

}  // namespace surf4::ivl
