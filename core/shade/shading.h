// The shared shading source (core/shade/shading.glsl) compiled as C++ with GLM's vector types,
// plus the uniforms it takes, built from a resolved View and the illumination parameters.
#pragma once

#define GLM_FORCE_PURE  // plain struct arithmetic: one float op per GLSL op, vectorised across points
#include <glm/glm.hpp>

#include "core/view/view.h"

namespace surf4::shade {

using glm::floatBitsToInt;
using glm::intBitsToFloat;
using glm::sqrt;
using glm::vec2;
using glm::vec4;

#define SURF4_PRECISE
#define SURF4_FN [[gnu::always_inline]] inline  // the per-point loop must inline it all to vectorise
// The table as 4 floats per entry: member loads gather, where a vec4 copy would not vectorise.
#define SURF4_COLORMAP_PARAM , const float* surf4_colormap_table
#define SURF4_COLORMAP_ARG , surf4_colormap_table
#define SURF4_COLORMAP_FETCH(i)                                                            \
  vec4(surf4_colormap_table[4 * (i)], surf4_colormap_table[4 * (i) + 1], surf4_colormap_table[4 * (i) + 2], \
       surf4_colormap_table[4 * (i) + 3])
#include "core/shade/shading.glsl"
#undef SURF4_PRECISE
#undef SURF4_FN
#undef SURF4_COLORMAP_PARAM
#undef SURF4_COLORMAP_ARG
#undef SURF4_COLORMAP_FETCH

// The illumination parameters of docs/DESIGN.md §6 (defaults chosen by looking at the gallery).
struct Illumination {
  double ambient = 0.15;    // Ia
  double specular = 2.0;    // ks
  double silhouette = 2.0;  // ki
  double boundary = 2.0;    // kb
};

// Vertex-stage uniforms of a view: its rows, centre and NDC scale rounded once to float.
Surf4View view_uniforms(const View& view);

// Fragment-stage uniforms: observer vectors of the view, illumination, and the transfer range
// [lo, hi] mapped onto the colormap. A degenerate range (hi <= lo, e.g. a constant t) maps lo
// to the colormap's middle rather than dividing by zero.
Surf4Shading shading_uniforms(const View& view, const Illumination& light, double range_lo, double range_hi);

// The window coordinate's half size for an image (GL viewport (0, 0, W, H)).
inline vec2 half_size(const View& view) {
  return vec2(0.5f * static_cast<float>(view.width), 0.5f * static_cast<float>(view.height));
}

}  // namespace surf4::shade
