#include "core/util/number_text.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "core/util/error.h"
#include "core/util/printable.h"

namespace surf4 {

std::string shortest_text(double v) {
  char buf[32];
  // Whole numbers as such (60, not 6e+01, which %.1g writes and which also reads back).
  if (std::isfinite(v) && v == std::trunc(v) && std::fabs(v) < 1e15) {
    std::snprintf(buf, sizeof buf, "%.0f", v);
    return buf;
  }
  for (int digits = 1; digits <= 17; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

std::vector<double> parse_numbers(std::string_view text, const std::string& option) {
  std::vector<double> out;
  std::size_t pos = 0;
  while (true) {
    const std::size_t comma = text.find(',', pos);
    const std::string item(text.substr(pos, comma == std::string_view::npos ? std::string_view::npos : comma - pos));
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(item.c_str(), &end);
    while (end && *end == ' ') ++end;
    // ERANGE with a finite result is an underflow (1e-310 is a subnormal, 1e-400 rounds to
    // 0): the nearest double stands; an overflow (1e400) is refused.
    if (item.empty() || end == item.c_str() || *end != '\0' || !std::isfinite(v) ||
        (errno == ERANGE && std::fabs(v) == HUGE_VAL))
      throw UsageError(option + ": '" + printable(item, 60) + "' is not a number (expected comma-separated numbers, got '" +
                       printable(std::string(text)) + "')");
    out.push_back(v);
    if (comma == std::string_view::npos) break;
    pos = comma + 1;
  }
  return out;
}

}  // namespace surf4
