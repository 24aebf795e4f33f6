// The interval evaluators' plan of a tape (detail/interval_plan.h).
#include "core/eval/detail/interval_plan.h"

#include <stdexcept>
#include <string>

namespace surf4::ivl {

void validate_tape(const Tape& tape) {
  const uint32_t first = tape.first_clause_slot();
  for (size_t i = 0; i < tape.clauses.size(); ++i) {
    const Clause& c = tape.clauses[i];
    const uint32_t out = first + static_cast<uint32_t>(i);
    const bool bad = c.op == Opcode::Const || c.op == Opcode::Var || c.out != out || c.a >= out ||
                     (arity(c.op) == 2 && c.b >= out);
    if (bad) throw std::invalid_argument("malformed tape: clause " + std::to_string(i));
  }
  for (uint32_t s : tape.outputs)
    if (s >= tape.num_slots()) throw std::invalid_argument("malformed tape: output slot");
  if (tape.num_vars < 0) throw std::invalid_argument("malformed tape: num_vars");
}

std::vector<int32_t> fused_plan(const Tape& tape) {
  const size_t n = tape.clauses.size();
  std::vector<int32_t> fused(n, kAlone);
  auto partner_op = [](Opcode op) {
    switch (op) {
      case Opcode::Sin: return Opcode::Cos;
      case Opcode::Cos: return Opcode::Sin;
      case Opcode::Sinh: return Opcode::Cosh;
      case Opcode::Cosh: return Opcode::Sinh;
      default: return op;
    }
  };
  for (size_t i = 0; i < n; ++i) {
    const Clause& c = tape.clauses[i];
    const Opcode want = partner_op(c.op);
    if (fused[i] != kAlone || want == c.op) continue;
    for (size_t j = i + 1; j < n; ++j) {
      if (fused[j] == kAlone && tape.clauses[j].op == want && tape.clauses[j].a == c.a) {
        fused[i] = static_cast<int32_t>(j);
        fused[j] = kFusedLater;
        break;
      }
    }
  }
  return fused;
}

}  // namespace surf4::ivl
