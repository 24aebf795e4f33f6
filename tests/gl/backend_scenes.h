// Scenes for the backend-independent suite: a preset sampled once (cached), prepared as a Scene
// by the library's pipeline (pipeline/scene_render.h), and rendered by either backend.
#pragma once

#include <array>
#include <cstdlib>
#include <map>
#include <string>

#include "core/expr/compile.h"
#include "core/expr/presets.h"
#include "core/geom/box.h"
#include "core/scene/scene.h"
#include "core/sample/sampler.h"
#include "gl/gl_renderer.h"
#include "gl/renderer_factory.h"
#include "pipeline/scene_render.h"

namespace surf4::test {

// Before any GL context in the test process: no shader cache written under $HOME.
inline const bool kShaderCacheDisabled = setenv("MESA_SHADER_CACHE_DISABLE", "true", 1) == 0;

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

// One frame of a library PreparedScene (pipeline/scene_render.h): its points and settings, and
// the uniforms of the scene's view.
struct PreparedScene {
  SplatPoints points;
  FrameUniforms uniforms;
  SplatSettings settings;
};

// Sampled point sets by (preset, depth), kept for the whole test run.
inline const PointSet& sampled(const std::string& preset, int depth) {
  static std::map<std::pair<std::string, int>, PointSet> cache;
  auto it = cache.find({preset, depth});
  if (it == cache.end()) {
    SampleOptions opt;
    opt.depth = depth;
    it = cache.emplace(std::make_pair(preset, depth), sample(compile_map(find_preset(preset)->map), Box::cube(4, -2, 2), opt))
             .first;
  }
  return it->second;
}

inline PreparedScene prepare(const BackendScene& s) {
  const PointSet& ps = sampled(s.preset, s.depth);
  Scene scene;
  scene.preset = s.preset;
  scene.depth = s.depth;
  scene.angles = s.angles;
  scene.width = scene.height = s.size;
  scene.ambient = s.light.ambient, scene.specular = s.light.specular;
  scene.silhouette = s.light.silhouette, scene.boundary = s.light.boundary;
  scene.boundary_distance = s.box_boundary ? BoundaryMode::Box : BoundaryMode::Off;
  scene.transfer = s.transfer;
  scene.colormap = s.colormap;
  scene.point_size = s.point_size;
  scene.composite = s.composite;
  scene.splat = s.splat;
  scene.background = s.background;
  scene.domain_colouring = s.domain_colouring;
  scene.domain_steps = s.domain_steps;
  const SceneSurface surface{nullptr, [] { return Box::cube(4, -2, 2); }};
  surf4::PreparedScene prepared = prepare_scene(scene, ps, surface, s.format);
  PreparedScene p;
  p.uniforms = prepared.uniforms(scene_view(scene, ps));
  p.points = std::move(prepared.points);
  p.settings = prepared.settings;
  return p;
}

inline Image render_raster(const PreparedScene& p) {
  return make_renderer(Backend::Raster, GlContextKind::OSMesa, 2)->render(p.points, p.uniforms, p.settings);
}

// One OSMesa renderer for the whole run: creating a context and compiling costs ~100 ms.
inline GlRenderer& shared_gl() {
  static GlRenderer renderer(GlContextKind::OSMesa);
  return renderer;
}

inline Image render_gl(const PreparedScene& p) { return shared_gl().render(p.points, p.uniforms, p.settings); }

}  // namespace surf4::test
