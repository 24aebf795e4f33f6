#include "core/render/frame.h"

namespace surf4 {

FrameUniforms frame_uniforms(const View& view, const shade::Illumination& light,
                             const shade::Colormap& colormap, double range_lo, double range_hi) {
  FrameUniforms u;
  u.view = shade::view_uniforms(view);
  u.shading = shade::shading_uniforms(view, light, range_lo, range_hi);
  u.colormap = &colormap.table[0].x;
  u.width = view.width;
  u.height = view.height;
  return u;
}

}  // namespace surf4
