// Scenes for the backend-independent suite (pipeline/backend_suite.h): a preset sampled once
// (cached for the test run), prepared by the library's pipeline, and rendered by either backend.
#pragma once

#include <cstdlib>
#include <string>

#include "core/geom/point_set.h"
#include "gl/gl_renderer.h"
#include "gl/renderer_factory.h"
#include "pipeline/backend_suite.h"

namespace surf4::test {

// Before any GL context in the test process: no shader cache written under $HOME.
inline const bool kShaderCacheDisabled = setenv("MESA_SHADER_CACHE_DISABLE", "true", 1) == 0;

// The scene description and the list are the library's (pipeline/backend_suite.h).
using surf4::BackendScene;

// One frame of a scene (pipeline/backend_suite.h's SuiteFrame).
using PreparedScene = SuiteFrame;

// Sampled point sets by (preset, depth), kept for the whole test run.
inline const PointSet& sampled(const std::string& preset, int depth) {
  static SuiteSamples cache;
  return cache.get(BackendScene{.name = "", .preset = preset, .depth = depth});
}

inline PreparedScene prepare(const BackendScene& s) { return prepare_suite_frame(s, sampled(s.preset, s.depth)); }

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
