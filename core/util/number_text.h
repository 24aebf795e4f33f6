// Numbers as text: the comma-separated lists of the command line, and the shortest text that
// reads back as the same double.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace surf4 {

// "a,b,c" -> numbers (spaces after a number allowed). Throws UsageError naming `option` for an
// item that is not a finite number; an underflow stands as the nearest double (1e-310).
std::vector<double> parse_numbers(std::string_view text, const std::string& option);

// The shortest text that strtod reads back as v (1e-310, not 0.000000; 0.15, not 0.1499...).
std::string shortest_text(double v);

}  // namespace surf4
