// compile_map / compile_scalar: parse, build the deduplicated graph, flatten to a tape.
#include "core/expr/compile.h"

#include "core/expr/detail/graph.h"
#include "core/expr/detail/parser.h"
#include "core/util/printable.h"

#include <algorithm>

namespace surf4 {
namespace {

std::string render_error(const std::string& message, const std::string& expression, int column) {
  // One line for the message, then the expression and a caret under the fault. Control
  // characters are shown as spaces so the caret stays aligned. A long expression is shown
  // as a window of 80 characters around the fault, "..." marking the cuts.
  constexpr size_t kHalf = 40;
  const size_t col = static_cast<size_t>(column < 0 ? 0 : column);
  const bool whole = expression.size() <= 2 * kHalf + 20;
  const size_t from = whole || col <= kHalf ? 0 : col - kHalf;
  const size_t to = whole ? expression.size() : std::min(expression.size(), col + kHalf);
  std::string shown = (from > 0 ? "..." : "") + expression.substr(std::min(from, expression.size()), to - std::min(from, to)) +
                      (to < expression.size() ? "..." : "");
  for (char& c : shown)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = ' ';
  const size_t caret = col - from + (from > 0 ? 3 : 0);
  return "error at column " + std::to_string(col + 1) + ": " + printable(message, 300) + "\n  " + shown + "\n  " +
         std::string(caret, ' ') + "^";
}

}  // namespace

ExprError::ExprError(std::string message, std::string expression, int column)
    : Error(ErrorCategory::Usage, render_error(message, expression, column)),
      message_(std::move(message)),
      expression_(std::move(expression)),
      column_(column) {}

Tape compile_map(std::string_view text, int num_vars) {
  if (num_vars < 1 || num_vars > 64) throw std::invalid_argument("compile_map: bad number of variables");
  ExprGraph graph(num_vars);
  std::vector<NodeId> outputs = parse_map(text, graph);
  return graph.flatten(outputs, variable_names(num_vars));
}

Tape compile_scalar(std::string_view text, int num_vars) {
  Tape t = compile_map(text, num_vars);
  if (t.num_outputs() != 1)
    throw ExprError("expected one expression, found " + std::to_string(t.num_outputs()) +
                        " comma-separated components",
                    std::string(text), static_cast<int>(text.find(',')));
  return t;
}

}  // namespace surf4
