// The recursive-descent parser of docs/DESIGN.md §1: text -> nodes of an ExprGraph, one per
// component of a comma-separated map. Errors are ExprError with the offending column.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "core/expr/detail/graph.h"

namespace surf4 {

// Names of the n variables as the parser accepts them: x y z w (the first min(n,4)) and
// x1..xn. Returns the canonical name of each (x y z w for n <= 4, else x1..xn).
std::vector<std::string> variable_names(int num_vars);

// Parses `text` into `graph`; returns one node per component.
std::vector<NodeId> parse_map(std::string_view text, ExprGraph& graph);

}  // namespace surf4
