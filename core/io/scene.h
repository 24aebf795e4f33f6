// A render's every parameter as one value (Scene), and its TOML file form: `surf4 render
// --save-scene` writes one, `--scene` reads one back (command-line options override it).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include "core/util/error.h"

namespace surf4 {

struct Scene {
  // [surface]: exactly one of f, preset, points
  std::string f, preset, points;
  // [sampling] (ignored with points)
  std::string domain = "-2,2";
  int depth = 28, refine = 2;
  bool refine_keep = false;
  std::string projector = "newton";
  uint64_t seed = 1;
  // [view]
  std::array<double, 6> angles{};              // θ1..θ6 in degrees
  int width = 1024, height = 1024;
  std::optional<double> scale;                 // unset: fit to the image
  std::optional<std::array<double, 4>> center; // unset: fit to the image
  // [light] (docs/DESIGN.md §6)
  double ambient = 0.15, specular = 2.0, silhouette = 2.0, boundary = 2.0;
  std::string boundary_distance = "embree";    // embree | box | off
  // [colour] (docs/DESIGN.md §7)
  std::string transfer = "atan2(y, x)";
  std::string colormap = "twilight";
  std::optional<std::array<double, 2>> range;  // unset: min and max over the points
  // [image]
  int point_size = 1;
  std::string composite = "over";
  std::array<double, 4> background{0.0, 0.0, 0.0, 1.0};
  double exposure = 0.0;                       // add's tone map; 0 = automatic
  std::string backend = "raster";
  int threads = 0;
};

// Unreadable file, TOML syntax error (with line and column), unknown key, wrong type.
// A Usage error: the file is the user's input.
class SceneFileError : public Error {
 public:
  explicit SceneFileError(const std::string& what) : Error(ErrorCategory::Usage, what) {}
};

std::string scene_to_toml(const Scene& scene);
// Writes through an AtomicFile. Throws OutputFileError when the file cannot be written.
void write_scene(const Scene& scene, const std::string& path);
// Keys absent from the file keep their defaults. Throws SceneFileError.
Scene read_scene(const std::string& path);

}  // namespace surf4
