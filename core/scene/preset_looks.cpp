#include "core/scene/preset_looks.h"

namespace surf4 {
namespace {

constexpr PresetLook kLooks[] = {
    {"a", {30, 20, 40, 10, 25, 15}, "atan2(y, x)", "twilight"},
    {"b", {20, 30, 10, 40, 20, 0}, "z", "viridis"},
    {"c", {15, 30, 45, 20, 10, 0}, "atan2(w, z)", "hsv"},
    {"d", {45, 30, 60, 20, 40, 10}, "atan2(y, x)", "hsv"},
    {"e", {10, 30, 20, 30, 15, 0}, "w", "hsv"},
    {"f", {25, 15, 35, 20, 30, 10}, "x", "plasma"},
    {"g", {20, 25, 30, 35, 40, 5}, "sqrt(x^2 + y^2)", "magma"},
    {"h", {20, 30, 25, 15, 20, 0}, "atan2(y, x)", "hsv"},
    {"i", {15, 30, 45, 20, 10, 0}, "atan2(y, x)", "twilight"},
    {"j", {10, 60, 20, 50, 30, 0}, "sqrt(x^2 + y^2)", "viridis"},
    {"k", {20, 30, 10, 40, 20, 0}, "w", "inferno"},
    {"fig1", {20, 30, 10, 40, 20, 0}, "x", "turbo"},
    {"cos", {20, 40, 30, 10, 50, 0}, "atan2(y, x)", "hsv"},
};

}  // namespace

std::span<const PresetLook> preset_looks() { return kLooks; }

const PresetLook* find_preset_look(std::string_view preset) {
  for (const PresetLook& l : kLooks)
    if (l.preset == preset) return &l;
  return nullptr;
}

Scene look_scene(const PresetLook& look) {
  Scene s;
  s.preset = std::string(look.preset);
  s.angles = look.angles;
  s.transfer = std::string(look.transfer);
  s.colormap = std::string(look.colormap);
  return s;
}

}  // namespace surf4
