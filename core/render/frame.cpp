#include "core/render/frame.h"

namespace surf4 {

std::string_view composite_name(Composite c) {
  switch (c) {
    case Composite::Over: return "over";
    case Composite::Add: return "add";
    case Composite::Max: return "max";
    case Composite::Mean: return "mean";
  }
  return "over";
}

std::optional<Composite> parse_composite(std::string_view name) {
  if (name == "over") return Composite::Over;
  if (name == "add") return Composite::Add;
  if (name == "max") return Composite::Max;
  if (name == "mean") return Composite::Mean;
  return std::nullopt;
}

std::string_view splat_name(SplatMode s) { return s == SplatMode::Surfel ? "surfel" : "point"; }

std::optional<SplatMode> parse_splat(std::string_view name) {
  if (name == "point") return SplatMode::Point;
  if (name == "surfel") return SplatMode::Surfel;
  return std::nullopt;
}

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
