// The gallery's looks: one per preset, in a scene that validates.
#include <gtest/gtest.h>

#include <string>

#include "core/expr/presets.h"
#include "core/scene/preset_looks.h"

namespace surf4 {
namespace {

TEST(PresetLooks, OneValidLookForEveryPreset) {
  EXPECT_EQ(preset_looks().size(), presets().size());
  for (const Preset& p : presets()) {
    const PresetLook* look = find_preset_look(p.name);
    ASSERT_NE(look, nullptr) << p.name;
    const Scene s = look_scene(*look);
    EXPECT_EQ(s.preset, std::string(p.name));
    EXPECT_NO_THROW(validate_scene(s)) << p.name;
  }
  EXPECT_EQ(find_preset_look("nope"), nullptr);
}

}  // namespace
}  // namespace surf4
