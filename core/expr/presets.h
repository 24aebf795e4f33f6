// The gallery of docs/DESIGN.md §8 (the paper's Table 1 plus its Figure 1 surface and the complex
// cosine graph), by name. All are maps R4 -> R2 over the default domain [-2,2]^4.
#pragma once

#include <span>
#include <string_view>

namespace surf4 {

struct Preset {
  std::string_view name;
  std::string_view map;          // "F1, F2" in the syntax of docs/DESIGN.md §1
  std::string_view description;  // one line for `surf4 presets`
  // The same surface as one complex equation G(u, v) = 0 (u = x + iy, v = z + iw) for
  // compile_complex_equation, or empty when the preset is not a complex curve.
  std::string_view complex_form;
};

std::span<const Preset> presets();
// nullptr when no preset has that name.
const Preset* find_preset(std::string_view name);

}  // namespace surf4
