// The two-backend suite: scenes that the CPU splatter and a GL driver must draw alike (the
// same pixels lit, mean absolute difference <= 0.5/255, <= 0.5 % of pixels off by > 2/255).
// Each scene is a preset sampled once, prepared by prepare_scene (pipeline/scene_render.h)
// and rendered by either backend. `surf4 diff --suite`, the viewer's cross-check and the GL
// tests all run this one list.
#pragma once

#include <array>
#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "core/geom/point_set.h"
#include "core/io/image_io.h"
#include "core/render/frame.h"
#include "core/render/renderer.h"
#include "core/render/splat_points.h"
#include "core/scene/scene.h"
#include "core/shade/shading.h"
#include "gl/image_diff.h"

namespace surf4 {

struct BackendScene {
  std::string name;
  std::string preset = "a";
  int depth = 18;
  std::array<double, 6> angles{30, 20, 40, 10, 25, 15};
  Composite composite = Composite::Over;
  SplatMode splat = SplatMode::Point;  // the paper's splats: these scenes test the point rule
  int point_size = 1;
  shade::Illumination light{};
  bool box_boundary = true;  // D by the paper's box rule, else none (fb = 1)
  std::string transfer = "atan2(y, x)";
  std::string colormap = "twilight";
  int size = 256;
  Image::Format format = Image::Format::RGBA8;
  // Transparent by default: alpha > 0 then marks the pixels some point covered.
  std::array<double, 4> background{0.0, 0.0, 0.0, 0.0};
  // Domain colouring of this complex value instead of transfer + colormap ("": none).
  std::string domain_colouring = "";
  int domain_steps = 0;
};

// The suite's scenes, in a fixed order: every compositing mode and point size, presets with
// and without the box boundary, wild angles, each illumination term alone, a cyclic colormap,
// domain colouring, and float output.
std::vector<BackendScene> backend_suite();

// One frame of a scene: its points and settings, and the uniforms of its view.
struct SuiteFrame {
  SplatPoints points;
  FrameUniforms uniforms;
  SplatSettings settings;
};

// The scene's preset sampled at its depth over [-2, 2]^4 (the suite's domain).
PointSet sample_suite_scene(const BackendScene& scene);
// Point sets by (preset, depth), each sampled once.
class SuiteSamples {
 public:
  const PointSet& get(const BackendScene& scene);

 private:
  std::map<std::pair<std::string, int>, PointSet> cache_;
};

// `points` must be the scene's samples (sample_suite_scene).
SuiteFrame prepare_suite_frame(const BackendScene& scene, const PointSet& points);

struct SuiteSceneResult {
  std::string name;
  std::size_t points = 0;
  ImageComparison comparison;
  bool pass = false;
  Image raster, gl;  // the two renders (background of alpha 0)
};

// Runs every scene on the splatter and on `gl`, compared with the suite's tolerance. With
// `gl_angle_offset` != 0 the GL side draws every scene with its first angle turned by that
// many degrees (a deliberately wrong driver: the check must then fail). `progress` (if given)
// is told of each scene when it is done.
std::vector<SuiteSceneResult> run_backend_suite(Renderer& gl, double gl_angle_offset = 0.0,
                                                const std::function<void(const SuiteSceneResult&)>& progress = {});

}  // namespace surf4
