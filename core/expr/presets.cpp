// The preset table of docs/DESIGN.md §8.
#include "core/expr/presets.h"

#include <array>

namespace surf4 {
namespace {

constexpr std::array<Preset, 13> kPresets = {{
    {"a", "y - 2*z*w, x - z^2 + w^2", "graph of the complex square U = V^2 (x+iy = (z+iw)^2)", "u - v^2"},
    {"b", "y^2 + z^2 - 1, x^2 + y^2 + (z+w)^2 - 1.44", "intersection of a cylinder and an ellipsoid", ""},
    {"c", "x^2 - y^2 - z^2 + w^2 - 0.5, 2*x*y - 2*z*w", "complex curve U^2 - V^2 = 0.5 (genus one)", "u^2 - v^2 - 0.5"},
    {"d", "x^2 + y^2 - 1, z^2 + w^2 - 1", "Clifford torus (no boundary in the domain)", ""},
    {"e", "x - exp(z)*cos(w), y - exp(z)*sin(w)", "graph of the complex exponential U = exp(V)", "u - exp(v)"},
    {"f", "x^2 + 3*x*z + cos(x*w) - 3*w + 1, 2*w*z + y^3 + x*y", "a transcendental surface", ""},
    {"g", "x^2*y^2 + z*w, z^2*w^2 + x*y", "a quartic surface", ""},
    {"h", "x^3 - 3*x*y^2 - z, 3*x^2*y - y^3 - w", "graph of the complex cube V = U^3", "u^3 - v"},
    {"i", "x^2 - y^2 - z^2 + w^2 - 1, 2*x*y - 2*z*w - 1", "complex curve U^2 - V^2 = 1 + i", "u^2 - v^2 - (1 + i)"},
    {"j", "x^2 + z^2 + w^2 - 0.64, y^2 + z^2 + w^2 - 0.64", "intersection of two spherical cylinders", ""},
    {"k", "y^2 + z^2 - 1, x^2 + y^2 + (z+w)^2 - 1", "cylinder and ellipsoid, touching case", ""},
    {"fig1", "(y - 0.2*w)^2 + z^2 - 1, x^2 + y^2 + (z+w)^2 - 0.49", "the surface of the paper's Figure 1", ""},
    {"cos", "z - cos(x)*cosh(y), w + sin(x)*sinh(y)", "graph of the complex cosine V = cos U", "v - cos(u)"},
}};

}  // namespace

std::span<const Preset> presets() { return kPresets; }

const Preset* find_preset(std::string_view name) {
  for (const Preset& p : kPresets)
    if (p.name == name) return &p;
  return nullptr;
}

}  // namespace surf4
