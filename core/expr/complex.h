// Complex input (docs/DESIGN.md §1, "Complex input"): an expression in u = x + i·y and
// v = z + i·w, lowered node by node to the real DAG of its real and imaginary parts, so the
// result is an ordinary tape that every evaluator runs unchanged.
#pragma once

#include <string_view>

#include "core/expr/tape.h"

namespace surf4 {

// One complex equation G(u, v) = 0 as the real map F = (Re G, Im G) in x y z w (a tape with
// two outputs). Throws ExprError (with the column) for bad syntax, an unknown name, more than
// one comma-separated expression, or a G that is real-valued (its zero set is not a surface).
Tape compile_complex_equation(std::string_view text);

// A complex-valued expression as the tape of (Re, Im), e.g. the value domain colouring shows.
// The same language as compile_complex_equation, but a real-valued expression is accepted.
Tape compile_complex_value(std::string_view text);

// A real-valued expression of complex sub-expressions ("arg(u)", "abs(v)", "re(v) + x"): a
// tape with one output. Throws ExprError when the value is not real (e.g. "u^2").
Tape compile_complex_real(std::string_view text);

// True when `text` names u, v, the unit i or a function only complex input has (conj re im
// arg): the words that make a scalar expression complex input.
bool uses_complex_input(std::string_view text);

// A scalar expression in x y z w (compile_scalar) or, when it uses complex input, a real value
// of complex sub-expressions (compile_complex_real). What --transfer takes.
Tape compile_real_expression(std::string_view text);

}  // namespace surf4
