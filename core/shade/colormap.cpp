// Colormap tables: matplotlib's published data (detail/colormap_data.inc) for the perceptual maps,
// computed ones for hsv and gray.
#include "core/shade/colormap.h"

#include <algorithm>
#include <cmath>

namespace surf4::shade {
namespace {

#include "core/shade/detail/colormap_data.inc"

std::array<vec4, 256> from_table(const float (&t)[256][3]) {
  std::array<vec4, 256> out;
  for (int i = 0; i < 256; ++i) out[i] = vec4(t[i][0], t[i][1], t[i][2], 1.0f);
  return out;
}

// HSV at full saturation and value, hue k/255 of the circle: red at both ends.
std::array<vec4, 256> hsv_table() {
  std::array<vec4, 256> out;
  for (int k = 0; k < 256; ++k) {
    const double h = 6.0 * k / 255.0;
    const int sector = std::min(5, static_cast<int>(h));
    const double f = h - sector;
    double r = 0, g = 0, b = 0;
    switch (sector) {
      case 0: r = 1, g = f, b = 0; break;
      case 1: r = 1 - f, g = 1, b = 0; break;
      case 2: r = 0, g = 1, b = f; break;
      case 3: r = 0, g = 1 - f, b = 1; break;
      case 4: r = f, g = 0, b = 1; break;
      default: r = 1, g = 0, b = 1 - f; break;
    }
    out[k] = vec4(static_cast<float>(r), static_cast<float>(g), static_cast<float>(b), 1.0f);
  }
  return out;
}

std::array<vec4, 256> gray_table() {
  std::array<vec4, 256> out;
  for (int k = 0; k < 256; ++k) {
    const float v = static_cast<float>(k / 255.0);
    out[k] = vec4(v, v, v, 1.0f);
  }
  return out;
}

const std::array<Colormap, 8>& all() {
  static const std::array<Colormap, 8> maps = {{
      {"viridis", false, from_table(kViridis)},
      {"magma", false, from_table(kMagma)},
      {"inferno", false, from_table(kInferno)},
      {"plasma", false, from_table(kPlasma)},
      {"turbo", false, from_table(kTurbo)},
      {"twilight", true, from_table(kTwilight)},
      {"hsv", true, hsv_table()},
      {"gray", false, gray_table()},
  }};
  return maps;
}

}  // namespace

std::span<const Colormap> colormaps() { return all(); }

const Colormap* find_colormap(std::string_view name) {
  for (const Colormap& c : all())
    if (c.name == name) return &c;
  return nullptr;
}

std::string colormap_names() {
  std::string s;
  for (const Colormap& c : all()) {
    if (!s.empty()) s += ", ";
    s += c.name;
  }
  return s;
}

}  // namespace surf4::shade
