// view_cloud_ply: the vertex stage of the splatter (the same uniforms and point rule) run once
// more, keeping the drawn points and their shaded colours instead of splatting them.
#include "pipeline/view_export.h"

#include <cstdint>
#include <cstring>
#include <vector>

#include "core/render/point_rule.h"
#include "core/render/resolve.h"
#include "core/shade/shading.h"

namespace surf4 {

std::optional<ExportDepth> parse_export_depth(std::string_view name) {
  if (name == "z") return ExportDepth::Z;
  if (name == "w") return ExportDepth::W;
  return std::nullopt;
}

std::string view_cloud_ply(const PreparedScene& prepared, const View& view, ExportDepth depth, std::size_t* count) {
  using shade::vec2;
  using shade::vec4;
  const SplatPoints& P = prepared.points;
  const FrameUniforms u = prepared.uniforms(view);
  const vec2 half = shade::half_size(view);
  const int size = prepared.settings.splat == SplatMode::Point ? prepared.settings.point_size : 1;
  const int bias = point_rule::pixel_bias(size);
  const Vec4d depth_row = depth == ExportDepth::Z ? view.r2() : view.r1();
  const Vec4d hidden_row = depth == ExportDepth::Z ? view.r1() : view.r2();
  constexpr std::size_t kVertexBytes = 5 * sizeof(float) + 3;
  std::vector<char> body;
  body.reserve(P.count / 2 * kVertexBytes);
  std::size_t n = 0;
  for (std::size_t k = 0; k < P.count; ++k) {
    const vec4 p(P.px[k], P.py[k], P.pz[k], P.pw[k]);
    const vec2 ndc = shade::surf4_ndc(p, u.view);
    if (!(ndc.x >= -1.0f && ndc.x <= 1.0f && ndc.y >= -1.0f && ndc.y <= 1.0f)) continue;
    const vec2 win = shade::surf4_window(ndc, half);
    const int x0 = point_rule::first_pixel(point_rule::snap_256(win.x), bias);
    const int y0 = point_rule::first_pixel(point_rule::snap_256(win.y), bias);
    if (!(x0 < view.width && x0 + size > 0 && y0 < view.height && y0 + size > 0)) continue;
    const vec4 c = shade::surf4_shade(vec4(P.ax[k], P.ay[k], P.az[k], P.aw[k]), vec4(P.bx[k], P.by[k], P.bz[k], P.bw[k]),
                                      P.t[k], P.d[k], u.shading, u.colormap);
    const Vec4d q{P.px[k] - view.center[0], P.py[k] - view.center[1], P.pz[k] - view.center[2], P.pw[k] - view.center[3]};
    auto along = [&](const Vec4d& r) {
      return static_cast<float>(view.scale * (r[0] * q[0] + r[1] * q[1] + r[2] * q[2] + r[3] * q[3]));
    };
    const float v[5] = {along(view.m1()), along(view.m2()), along(depth_row), along(hidden_row), P.t[k]};
    const uint8_t rgb[3] = {render::unorm8(c.x), render::unorm8(c.y), render::unorm8(c.z)};
    const std::size_t at = body.size();
    body.resize(at + kVertexBytes);
    std::memcpy(body.data() + at, v, sizeof v);  // little-endian hosts only (x86-64, arm64)
    std::memcpy(body.data() + at + sizeof v, rgb, 3);
    ++n;
  }
  const char* depth_name = depth == ExportDepth::Z ? "Z (r2)" : "W (r1)";
  const char* hidden_name = depth == ExportDepth::Z ? "W (r1)" : "Z (r2)";
  std::string out = "ply\nformat binary_little_endian 1.0\ncomment surf4 view cloud: x, y = screen axes; z = the view's ";
  out += depth_name;
  out += " axis; hidden = its ";
  out += hidden_name;
  out += " axis; t = the transfer value; colours as rendered\nelement vertex " + std::to_string(n) +
         "\nproperty float x\nproperty float y\nproperty float z\nproperty float hidden\nproperty float t\n"
         "property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n";
  out.append(body.data(), body.size());
  if (count) *count = n;
  return out;
}

}  // namespace surf4
