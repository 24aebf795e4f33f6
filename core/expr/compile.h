// From text to tape: parse an expression or a comma-separated map, build the deduplicated,
// constant-folded graph, and flatten it. This is the front door of the expression engine.
#pragma once

#include <string>
#include <string_view>

#include "core/util/error.h"
#include "core/expr/tape.h"

namespace surf4 {

// A rejected expression: what is wrong, and where (0-based column into the text).
// what() is the full message: "error at column 3: ...", the expression, and a caret line.
// A Usage error.
class ExprError : public Error {
 public:
  ExprError(std::string message, std::string expression, int column);
  const std::string& message() const { return message_; }
  const std::string& expression() const { return expression_; }
  int column() const { return column_; }

 private:
  std::string message_, expression_;
  int column_;
};

// Variables: x y z w name coordinates 0..3 (those below num_vars), and x1..xn name 0..n-1.
// compile_map accepts "F1, F2, ..." (any number of components >= 1); throws ExprError.
Tape compile_map(std::string_view text, int num_vars = 4);

// A single scalar expression (exactly one component), e.g. a transfer function.
Tape compile_scalar(std::string_view text, int num_vars = 4);

}  // namespace surf4
