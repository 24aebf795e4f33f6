// User text quoted back in messages: bytes that are not printable ASCII become \xHH (two hex
// digits), and a long value is cut, saying how long it was, so a 20 MB value or a stray
// control byte cannot flood or garble the terminal.
#pragma once

#include <cstdio>
#include <string>
#include <string_view>

namespace surf4 {

inline std::string escape_byte(unsigned char c) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "\\x%02X", c);
  return buf;
}

// `text` escaped and cut to about `max` bytes of it.
inline std::string printable(std::string_view text, std::size_t max = 120) {
  std::string out;
  const std::size_t shown = text.size() > max ? max : text.size();
  for (std::size_t i = 0; i < shown; ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c >= 0x20 && c < 0x7f) out += static_cast<char>(c);
    else if (c == '\t') out += "\\t";
    else if (c == '\n') out += "\\n";
    else out += escape_byte(c);
  }
  if (shown < text.size()) out += "... (" + std::to_string(text.size()) + " bytes)";
  return out;
}

}  // namespace surf4
