// Printing a tape, one clause per line.
#include "core/expr/tape.h"

#include <cstdio>

namespace surf4 {

std::string Tape::to_string() const {
  std::string s;
  char buf[160];
  for (size_t k = 0; k < constants.size(); ++k) {
    std::snprintf(buf, sizeof buf, "s%zu = const %.17g\n", first_constant_slot() + k, constants[k].value);
    s += buf;
  }
  for (const Clause& c : clauses) {
    int ar = arity(c.op);
    std::string op(name(c.op));
    if (c.op == Opcode::PowInt)
      std::snprintf(buf, sizeof buf, "s%u = %s s%u %d\n", c.out, op.c_str(), c.a, c.imm);
    else if (ar == 1)
      std::snprintf(buf, sizeof buf, "s%u = %s s%u\n", c.out, op.c_str(), c.a);
    else
      std::snprintf(buf, sizeof buf, "s%u = %s s%u s%u\n", c.out, op.c_str(), c.a, c.b);
    s += buf;
  }
  s += "outputs";
  for (uint32_t o : outputs) s += " s" + std::to_string(o);
  s += "\n";
  return s;
}

}  // namespace surf4
