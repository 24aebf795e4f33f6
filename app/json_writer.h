// Minimal JSON output for --json and --stats: numbers printed so they read back exactly
// (%.17g), non-finite numbers as the strings "inf", "-inf", "nan" (JSON has no literals).
#pragma once

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace surf4::app {

inline std::string json_number(double v) {
  if (std::isnan(v)) return "\"nan\"";
  if (std::isinf(v)) return v > 0 ? "\"inf\"" : "\"-inf\"";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

inline std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\', out += c;
    else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
    } else out += c;
  }
  return out + "\"";
}

// Builds one flat JSON object, key by key, in insertion order.
class JsonObject {
 public:
  JsonObject& add_raw(const std::string& key, const std::string& raw) {
    body_ += (body_.empty() ? "" : ", ") + json_string(key) + ": " + raw;
    return *this;
  }
  JsonObject& add(const std::string& key, double v) { return add_raw(key, json_number(v)); }
  JsonObject& add(const std::string& key, const std::string& s) { return add_raw(key, json_string(s)); }
  JsonObject& add(const std::string& key, const std::vector<double>& v) {
    std::string raw = "[";
    for (size_t i = 0; i < v.size(); ++i) raw += (i ? ", " : "") + json_number(v[i]);
    return add_raw(key, raw + "]");
  }
  std::string str() const { return "{" + body_ + "}"; }

 private:
  std::string body_;
};

}  // namespace surf4::app
