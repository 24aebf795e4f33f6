// The colormaps g of docs/DESIGN.md §7 as 256-entry float tables (the shading source interpolates
// between entries): viridis magma inferno plasma turbo twilight hsv gray.
#pragma once

#include <array>
#include <span>
#include <string>
#include <string_view>

#include "core/shade/shading.h"

namespace surf4::shade {

struct Colormap {
  std::string_view name;
  bool cyclic;                   // first and last entries agree (for phases such as atan2(y,x))
  std::array<vec4, 256> table;   // rgb in [0,1], alpha 1
};

// All colormaps, in a fixed order.
std::span<const Colormap> colormaps();
// nullptr when no colormap has that name.
const Colormap* find_colormap(std::string_view name);
// "viridis, magma, ..." for messages and --help.
std::string colormap_names();

}  // namespace surf4::shade
