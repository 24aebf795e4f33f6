#include "core/render/renderer.h"

namespace surf4 {

Image Renderer::render(const SplatPoints& points, const FrameUniforms& uniforms, const SplatSettings& settings,
                       SplatStats* stats) {
  Image image;
  render_into(points, uniforms, settings, image, stats);
  return image;
}

}  // namespace surf4
