// libFuzzer target for scene files: the bytes become a .toml file and go to
// surf4::read_scene. A rejection must be a SceneFileError; an accepted scene must survive
// scene_to_toml and read_scene again as an equal scene (so --save-scene reproduces a render).
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <string>
#include <string_view>

#include "core/io/scene.h"
#include "fuzz/fuzz_temp_file.h"

namespace {

constexpr const char* kTarget = "scene_fuzz";
using surf4_fuzz::fail;

surf4_fuzz::TempDir& temp() {
  static surf4_fuzz::TempDir dir;
  return dir;
}

// Equal values; NaN equals NaN (TOML has nan, and a NaN read back is still the same setting).
bool same(double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); }
template <std::size_t N>
bool same(const std::array<double, N>& a, const std::array<double, N>& b) {
  for (std::size_t i = 0; i < N; ++i)
    if (!same(a[i], b[i])) return false;
  return true;
}
template <typename T>
bool same(const std::optional<T>& a, const std::optional<T>& b) {
  return a.has_value() == b.has_value() && (!a || same(*a, *b));
}

// Names the first field that differs, or returns nullptr.
const char* difference(const surf4::Scene& a, const surf4::Scene& b) {
  if (a.f != b.f) return "surface.f";
  if (a.preset != b.preset) return "surface.preset";
  if (a.points != b.points) return "surface.points";
  if (a.domain != b.domain) return "sampling.domain";
  if (a.depth != b.depth) return "sampling.depth";
  if (a.refine != b.refine) return "sampling.refine";
  if (a.refine_keep != b.refine_keep) return "sampling.refine_keep";
  if (a.projector != b.projector) return "sampling.projector";
  if (a.seed != b.seed) return "sampling.seed";
  if (!same(a.angles, b.angles)) return "view.angles";
  if (a.width != b.width) return "view.width";
  if (a.height != b.height) return "view.height";
  if (!same(a.scale, b.scale)) return "view.scale";
  if (!same(a.center, b.center)) return "view.center";
  if (!same(a.ambient, b.ambient)) return "light.ambient";
  if (!same(a.specular, b.specular)) return "light.specular";
  if (!same(a.silhouette, b.silhouette)) return "light.silhouette";
  if (!same(a.boundary, b.boundary)) return "light.boundary";
  if (a.boundary_distance != b.boundary_distance) return "light.boundary_distance";
  if (a.transfer != b.transfer) return "colour.transfer";
  if (a.colormap != b.colormap) return "colour.colormap";
  if (!same(a.range, b.range)) return "colour.range";
  if (a.point_size != b.point_size) return "image.point_size";
  if (a.composite != b.composite) return "image.composite";
  if (!same(a.background, b.background)) return "image.background";
  if (!same(a.exposure, b.exposure)) return "image.exposure";
  if (a.backend != b.backend) return "image.backend";
  if (a.threads != b.threads) return "image.threads";
  return nullptr;
}

// A string scene_to_toml cannot write yet: toml++ 3.3 prints a string with a line break as a
// multi-line literal string even when the string holds three single quotes, and the file it
// writes does not parse (colormap = "x\n'''" is saved as colormap = '''x, a line break, and
// six quotes, which read_scene rejects). A bug of the writer, reported and left to it; such
// scenes are skipped so that the fuzzer keeps looking for other round-trip failures.
bool writer_cannot_quote(const surf4::Scene& s) {
  for (const std::string* v : {&s.f, &s.preset, &s.points, &s.domain, &s.projector, &s.boundary_distance,
                               &s.transfer, &s.colormap, &s.composite, &s.backend})
    if (v->find("'''") != std::string::npos) return true;
  return false;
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
  if (writer_cannot_quote(scene)) return 0;
  const std::string saved = surf4::scene_to_toml(scene);
  const std::string again_path = temp().write("again.toml", saved);
  surf4::Scene again;
  try {
    again = surf4::read_scene(again_path);
  } catch (const surf4::SceneFileError& e) {
    std::fprintf(stderr, "%s\n--- saved as ---\n%s\n", e.what(), saved.c_str());
    fail(kTarget, "a scene that was read does not read back after scene_to_toml");
  }
  if (const char* field = difference(scene, again)) {
    std::fprintf(stderr, "field %s differs; saved as:\n%s\n", field, saved.c_str());
    fail(kTarget, "scene_to_toml and read_scene changed the scene");
  }
  return 0;
}
