// Uniforms for the shared shading source: the double-precision view and parameters rounded
// once to float, exactly what the GL backend uploads.
#include "core/shade/shading.h"

namespace surf4::shade {
namespace {

vec4 to_vec4(const Vec4d& v) {
  return vec4(static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2]),
              static_cast<float>(v[3]));
}

}  // namespace

Surf4View view_uniforms(const View& view) {
  const std::array<double, 2> ns = view.ndc_scale();
  Surf4View u;
  u.m1 = to_vec4(view.m1());
  u.m2 = to_vec4(view.m2());
  u.center = to_vec4(view.center);
  u.ndc_scale = vec2(static_cast<float>(view.scale * ns[0]), static_cast<float>(view.scale * ns[1]));
  return u;
}

Surf4Shading shading_uniforms(const View& view, const Illumination& light, double range_lo,
                              double range_hi) {
  Surf4Shading s;
  s.r1 = to_vec4(view.r1());
  s.r2 = to_vec4(view.r2());
  s.ambient = static_cast<float>(light.ambient);
  s.specular = static_cast<float>(light.specular);
  s.silhouette = static_cast<float>(light.silhouette);
  s.boundary = static_cast<float>(light.boundary);
  s.domain_colouring = 0.0f;  // the colormap; render's domain colouring sets it (pipeline/scene_render.h)
  if (range_hi > range_lo) {
    s.range_lo = static_cast<float>(range_lo);
    s.range_scale = static_cast<float>(1.0 / (range_hi - range_lo));
  } else {  // constant t: u = (t − (lo − ½))·1 = ½ at t = lo
    s.range_lo = static_cast<float>(range_lo - 0.5);
    s.range_scale = 1.0f;
  }
  return s;
}

}  // namespace surf4::shade
