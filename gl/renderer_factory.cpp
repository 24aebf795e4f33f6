#include "gl/renderer_factory.h"

#include "raster/splatter.h"

namespace surf4 {

std::unique_ptr<Renderer> make_renderer(Backend backend, GlContextKind gl_context, int threads) {
  if (backend == Backend::Gl) return std::make_unique<GlRenderer>(gl_context);
  return std::make_unique<Splatter>(threads);
}

}  // namespace surf4
