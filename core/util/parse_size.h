// Image sizes given as "WxH" on the command line.
#pragma once

#include <string>

namespace surf4 {

struct SizeWxH {
  int width = 0, height = 0;
};

// Parses "WxH" (two integers and an 'x', nothing after them) with both sides in
// [min_side, max_side]. Throws UsageError "<option>: expected WxH with sides
// <min_side>..<max_side>, got '<text>'" otherwise, so every option that takes a size says
// the same thing, with its own bounds.
SizeWxH parse_size(const std::string& text, const std::string& option, int min_side, int max_side);

}  // namespace surf4
