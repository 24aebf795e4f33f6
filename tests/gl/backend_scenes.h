// Scenes for the backend-independent suite: a preset sampled once (cached), shaded as a scene
// says, turned into the splatter's inputs, and rendered by either backend.
#pragma once

#include <array>
#include <cstdlib>
#include <map>
#include <string>

#include "core/expr/compile.h"
#include "core/expr/presets.h"
#include "core/geom/box.h"
#include "core/sample/sampler.h"
#include "core/shade/colormap.h"
#include "core/shade/point_attributes.h"
#include "core/view/view.h"
#include "gl/gl_renderer.h"
#include "raster/splatter.h"

namespace surf4::test {

// Before any GL context in the test process: no shader cache written under $HOME.
inline const bool kShaderCacheDisabled = setenv("MESA_SHADER_CACHE_DISABLE", "true", 1) == 0;

struct BackendScene {
  std::string name;
  std::string preset = "a";
  int depth = 18;
  std::array<double, 6> angles{30, 20, 40, 10, 25, 15};
  Composite composite = Composite::Over;
  int point_size = 1;
  shade::Illumination light{};
  bool box_boundary = true;  // D by the paper's box rule, else none (fb = 1)
  std::string transfer = "atan2(y, x)";
  std::string colormap = "twilight";
  int size = 256;
  Image::Format format = Image::Format::RGBA8;
};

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
  const std::vector<float> t = shade::evaluate_transfer(compile_scalar(s.transfer, 4), ps);
  const auto [lo, hi] = shade::finite_range(t);
  std::vector<float> d;
  if (s.box_boundary) d = shade::box_boundary_distance(ps, Box::cube(4, -2, 2));
  ViewSpec spec;
  spec.angles_deg = s.angles;
  spec.width = spec.height = s.size;
  const View view = resolve_view(spec, &ps);
  PreparedScene p;
  p.points = make_splat_points(ps, t, d);
  p.uniforms = frame_uniforms(view, s.light, *shade::find_colormap(s.colormap), lo, hi);
  p.settings.composite = s.composite;
  p.settings.point_size = s.point_size;
  // Transparent background: alpha > 0 then marks the pixels some point covered.
  p.settings.background = {0.0f, 0.0f, 0.0f, 0.0f};
  p.settings.format = s.format;
  return p;
}

inline Image render_raster(const PreparedScene& p) {
  Splatter splatter(2);
  return splatter.render(p.points, p.uniforms, p.settings);
}

// One OSMesa renderer for the whole run: creating a context and compiling costs ~100 ms.
inline GlRenderer& shared_gl() {
  static GlRenderer renderer(GlContextKind::OSMesa);
  return renderer;
}

inline Image render_gl(const PreparedScene& p) { return shared_gl().render(p.points, p.uniforms, p.settings); }

}  // namespace surf4::test
