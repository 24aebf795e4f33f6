#include "gl/renderer_factory.h"

#include "raster/splatter.h"

namespace surf4 {

std::string_view backend_name(Backend backend) { return backend == Backend::Gl ? "gl" : "raster"; }

std::optional<Backend> parse_backend(std::string_view name) {
  if (name == "raster") return Backend::Raster;
  if (name == "gl") return Backend::Gl;
  return std::nullopt;
}

std::unique_ptr<Renderer> make_renderer(Backend backend, GlContextKind gl_context, int threads) {
  if (backend == Backend::Gl) return std::make_unique<GlRenderer>(gl_context);
  return std::make_unique<Splatter>(threads);
}

}  // namespace surf4
