// Tape transforms: fixing a variable of a compiled map to a constant, which turns F on R^n
// into its restriction to an axis-aligned hyperplane (a facet of the domain box) on R^(n-1).
#pragma once

#include "core/expr/tape.h"

namespace surf4 {

// The tape of x -> F(x_0, .., x_{var-1}, value, x_var, .., x_{n-2}): variable `var` becomes
// the exact constant `value` (appended to the constants), the variables after it move
// down one slot, and clauses keep their slots (one variable fewer, one constant more).
// Evaluating the result at a point equals evaluating F at that point with `value`
// inserted, bit for bit, in every mode. Throws std::invalid_argument when var is not in
// [0, num_vars) or value is not finite.
Tape bind_variable(const Tape& tape, int var, double value);

}  // namespace surf4
