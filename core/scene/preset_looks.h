// How the gallery shows each preset (`surf4 demo`, the surfel benchmark and tests): a view that
// separates its sheets and a transfer function that says something about it (phases of complex
// graphs on cyclic colormaps, a coordinate elsewhere).
#pragma once

#include <span>
#include <string_view>

#include "core/scene/scene.h"

namespace surf4 {

struct PresetLook {
  std::string_view preset;
  SceneAngles angles;
  std::string_view transfer, colormap;
};

// One look per preset of `surf4 presets`, in the gallery's order.
std::span<const PresetLook> preset_looks();
// The look of `preset`, or nullptr.
const PresetLook* find_preset_look(std::string_view preset);
// A scene of the preset in its look; every other field keeps its default.
Scene look_scene(const PresetLook& look);

}  // namespace surf4
