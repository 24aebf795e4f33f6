// bind_variable: a variable slot becomes a constant slot (appended to the constants) and every
// reference to a variable or constant slot is renumbered; clause slots do not move.
#include "core/expr/bind.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace surf4 {

Tape bind_variable(const Tape& tape, int var, double value) {
  if (var < 0 || var >= tape.num_vars)
    throw std::invalid_argument("bind_variable: variable " + std::to_string(var) + " out of range [0, " +
                                std::to_string(tape.num_vars) + ")");
  if (!std::isfinite(value)) throw std::invalid_argument("bind_variable: value is not finite");
  Tape out;
  out.num_vars = tape.num_vars - 1;
  out.var_names = tape.var_names;
  if (static_cast<int>(out.var_names.size()) > var) out.var_names.erase(out.var_names.begin() + var);
  out.constants = tape.constants;
  // A double is its own exact enclosure.
  out.constants.push_back({value, value, value});

  const uint32_t n = static_cast<uint32_t>(tape.num_vars);
  const uint32_t bound = static_cast<uint32_t>(var);
  const uint32_t new_constant = out.first_constant_slot() + static_cast<uint32_t>(tape.constants.size());
  // Old layout: [vars 0..n) [constants n..n+K) [clauses]; new layout: [vars 0..n-1)
  // [constants n-1..n+K) [clauses], so the first clause slot is unchanged.
  auto remap = [&](uint32_t s) -> uint32_t {
    if (s < bound) return s;
    if (s == bound) return new_constant;
    if (s < n) return s - 1;
    if (s < tape.first_clause_slot()) return s - 1;
    return s;
  };
  out.clauses = tape.clauses;
  for (Clause& c : out.clauses) {
    c.a = remap(c.a);
    c.b = remap(c.b);
  }
  out.outputs = tape.outputs;
  for (uint32_t& o : out.outputs) o = remap(o);
  return out;
}

}  // namespace surf4
