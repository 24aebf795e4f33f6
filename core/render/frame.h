// The frame contract every backend draws to: how points composite (Composite), the settings and
// uniforms of one frame, and what a frame reports. It lives below the backends so that each of
// them (raster/, gl/) implements it without including another backend's headers.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <span>
#include <string_view>

#include "core/io/image_io.h"
#include "core/shade/colormap.h"
#include "core/shade/shading.h"
#include "core/util/enum_names.h"
#include "core/view/view.h"

namespace surf4 {

// The compositing modes of docs/DESIGN.md §5.
//  - Over: the point last in buffer order wins its pixels (GL, blending and depth test off).
//  - Add: shaded colours summed per pixel in buffer order (GL_FUNC_ADD, ONE, ONE into RGBA32F),
//    then tone-mapped: out = 1 − exp(−k·sum) per channel, k = `exposure`, or when exposure is
//    0, k = 1/(mean over covered pixels of the sum's largest channel), so an average pixel
//    shows 1 − 1/e ≈ 0.63 of full intensity.
//  - Max: the per-channel maximum of the shaded colours (GL_MAX).
//  - Mean: Σ w·colour / Σ w per pixel, w the splat's weight at the pixel (1 for point splats):
//    float sums, then one division (core/render/resolve.h). The order of the points changes
//    only the sums' rounding (docs/DESIGN.md §5, surfels).
// Pixels no point covers show the background in every mode.
enum class Composite { Over, Add, Max, Mean };
inline constexpr EnumName<Composite> kCompositeNames[] = {
    {Composite::Over, "over"}, {Composite::Add, "add"}, {Composite::Max, "max"}, {Composite::Mean, "mean"}};
constexpr std::span<const EnumName<Composite>> enum_names(Composite) { return kCompositeNames; }
constexpr std::string_view composite_name(Composite c) { return enum_name(c); }
constexpr std::optional<Composite> parse_composite(std::string_view name) { return parse_enum<Composite>(name); }

inline constexpr int kMaxPointSize = 16;

// How a point becomes pixels (docs/DESIGN.md §5):
//  - Point: a square of point_size pixels under GL's point rule (core/render/point_rule.h).
//  - Surfel: the tangent disc the point stands for (SplatPoints::radius, or estimated from its
//    neighbours, core/render/surfel.h), mapped by the view to a screen ellipse and widened by a
//    low-pass of ½ px², rasterised with a truncated Gaussian weight
//    (surf4_surfel_* in core/shade/shading.glsl).
enum class SplatMode { Point, Surfel };
inline constexpr EnumName<SplatMode> kSplatModeNames[] = {{SplatMode::Point, "point"}, {SplatMode::Surfel, "surfel"}};
constexpr std::span<const EnumName<SplatMode>> enum_names(SplatMode) { return kSplatModeNames; }
constexpr std::string_view splat_name(SplatMode s) { return enum_name(s); }
constexpr std::optional<SplatMode> parse_splat(std::string_view name) { return parse_enum<SplatMode>(name); }

// The surfel footprint's Gaussian σ is surfel_scale × the point's radius (its truncation at
// 2σ). The value below is the one measured to close the holes of every preset at its demo
// view from 256² to 2048² (bench/RESULTS.md, surfel quality).
inline constexpr float kDefaultSurfelScale = 3.0f;
inline constexpr float kMaxSurfelScale = 8.0f;

struct SplatSettings {
  Composite composite = Composite::Over;
  SplatMode splat = SplatMode::Point;
  int point_size = 1;                                // 1..kMaxPointSize pixels, square (Point only)
  float surfel_scale = kDefaultSurfelScale;          // (0, kMaxSurfelScale] (Surfel only)
  std::array<float, 4> background{0.0f, 0.0f, 0.0f, 1.0f};
  Image::Format format = Image::Format::RGBA8;       // of the image returned
  float exposure = 0.0f;                             // Add's k; 0 = automatic
};

// Everything one frame needs besides the points: what the GL backend uploads as uniforms.
struct FrameUniforms {
  shade::Surf4View view;
  shade::Surf4Shading shading;
  const float* colormap = nullptr;  // 256 entries of r, g, b, a
  int width = 0, height = 0;
};

FrameUniforms frame_uniforms(const View& view, const shade::Illumination& light,
                             const shade::Colormap& colormap, double range_lo, double range_hi);

struct SplatStats {
  std::size_t drawn = 0;  // points with at least one pixel in the image
  // Of the frame's time, what estimating the surfel radii and weights took (core/render/surfel.h;
  // once per point set, so 0 when they were cached or not needed).
  double ms_surfel_inputs = 0;
};

}  // namespace surf4
