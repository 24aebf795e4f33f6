#include "core/util/parse_size.h"

#include <cstdio>

#include "core/util/error.h"

namespace surf4 {

SizeWxH parse_size(const std::string& text, const std::string& option, int min_side, int max_side) {
  int w = 0, h = 0;
  char tail = 0;  // anything after the height: "8x8px" is refused, not read as 8x8
  if (std::sscanf(text.c_str(), "%dx%d%c", &w, &h, &tail) != 2 || w < min_side || h < min_side || w > max_side ||
      h > max_side)
    throw UsageError(option + ": expected WxH with sides " + std::to_string(min_side) + ".." + std::to_string(max_side) +
                     ", got '" + text + "'");
  return {w, h};
}

}  // namespace surf4
