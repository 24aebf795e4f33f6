// libFuzzer target for scene files: the bytes become a .toml file and go to
// surf4::read_scene. A rejection must be a SceneFileError; an accepted scene must survive
// scene_to_toml and read_scene again as an equal scene (so --save-scene reproduces a render).
#include <cstdint>
#include <cstdio>
#include <type_traits>
#include <string>
#include <string_view>

#include "core/scene/scene.h"
#include "fuzz/fuzz_temp_file.h"

namespace {

constexpr const char* kTarget = "scene_fuzz";
using surf4_fuzz::fail;

surf4_fuzz::TempDir& temp() {
  static surf4_fuzz::TempDir dir;
  return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = temp().write("input.toml", std::string_view(reinterpret_cast<const char*>(data), size));
  surf4::Scene scene;
  try {
    scene = surf4::read_scene(path);
  } catch (const surf4::SceneFileError&) {
    return 0;  // any other exception escapes: libFuzzer reports it as a crash
  }
  const std::string saved = surf4::scene_to_toml(scene);
  const std::string again_path = temp().write("again.toml", saved);
  surf4::Scene again;
  try {
    again = surf4::read_scene(again_path);
  } catch (const surf4::SceneFileError& e) {
    std::fprintf(stderr, "%s\n--- saved as ---\n%s\n", e.what(), saved.c_str());
    fail(kTarget, "a scene that was read does not read back after scene_to_toml");
  }
  // Fields compare by their text (field_text is exact for every type, and NaN reads back as
  // NaN: the same setting).
  if (const std::string field = surf4::first_difference(scene, again); !field.empty()) {
    std::fprintf(stderr, "field %s differs; saved as:\n%s\n", field.c_str(), saved.c_str());
    fail(kTarget, "scene_to_toml and read_scene changed the scene");
  }
  return 0;
}
