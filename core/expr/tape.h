// The flattened form of a compiled map F: a list of clauses in evaluation order, shared by
// every evaluator. Slots are numbered: variables first, then constants, then one per clause.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/ops/opcode.h"

namespace surf4 {

// A literal or folded constant: its nearest double and a rigorous enclosure of the exact
// value (lo == hi == value when the decimal or the folded result is exactly representable).
struct TapeConstant {
  double value;
  double lo, hi;
};

// One operation: slot `out` = op(slot a, slot b) with integer immediate `imm` (PowInt's n).
// Unary ops ignore b; out is always the clause's own slot (first_clause_slot() + index).
struct Clause {
  Opcode op;
  int32_t imm;
  uint32_t out, a, b;
};

struct Tape {
  int num_vars = 0;
  std::vector<std::string> var_names;    // "x", "y", ... as the parser saw them
  std::vector<TapeConstant> constants;   // slot num_vars + k
  std::vector<Clause> clauses;           // slot first_clause_slot() + i
  std::vector<uint32_t> outputs;         // one slot per component of the map

  uint32_t first_constant_slot() const { return static_cast<uint32_t>(num_vars); }
  uint32_t first_clause_slot() const { return static_cast<uint32_t>(num_vars + constants.size()); }
  uint32_t num_slots() const { return first_clause_slot() + static_cast<uint32_t>(clauses.size()); }
  int num_outputs() const { return static_cast<int>(outputs.size()); }

  // One clause per line ("s7 = mul s4 s5"), for debugging and tests.
  std::string to_string() const;
};

}  // namespace surf4
