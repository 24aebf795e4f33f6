// The splatter's surfel replay (docs/DESIGN.md §5, "The splatter": buckets, bands, 16-pixel
// blocks, the branch-free path for small footprints) against the definition it implements: every
// point in buffer order, the shared weight at every pixel centre near it, composited one pixel
// at a time. The two must agree bit for bit, in every compositing mode, for small and large
// footprints and for footprints cut by the image's edges.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "bench/bench_points.h"
#include "core/render/resolve.h"
#include "core/render/surfel.h"
#include "core/shade/colormap.h"
#include "pipeline/scene_render.h"
#include "raster/splatter.h"

namespace surf4 {
namespace {

using shade::vec2;
using shade::vec4;

// A Clifford torus at random parameters (bench/bench_points.h), with transfer values and
// boundary distances.
SplatPoints torus_points(std::size_t n, uint64_t seed, PointSet* out) {
  PointSet& ps = *out;
  ps = bench::clifford_torus(n, seed);
  std::vector<float> t(n), d(n);
  for (std::size_t i = 0; i < n; ++i) {
    t[i] = ps.point(i)[0] + ps.point(i)[3];
    d[i] = 0.05f + 0.5f * static_cast<float>(i % 97) / 97.0f;
  }
  return make_splat_points(ps, t, d);
}

FrameUniforms torus_uniforms(const PointSet& ps, int w, int h, float zoom) {
  ViewSpec spec;
  spec.angles_deg = {30, 20, 40, 10, 25, 15};
  spec.width = w;
  spec.height = h;
  const View view = resolve_view(spec, &ps);
  FrameUniforms u = frame_uniforms(view, shade::Illumination{}, *shade::find_colormap("viridis"), -2.0, 2.0);
  u.view.ndc_scale = u.view.ndc_scale * zoom;  // zoom > 1: the surface overflows the image's edges
  return u;
}

// The definition, one point and one pixel at a time.
Image reference(const SplatPoints& P, const FrameUniforms& U, const SplatSettings& st) {
  const int W = U.width, H = U.height;
  const SurfelInputs in = surfel_inputs(P);
  const vec2 half(0.5f * static_cast<float>(W), 0.5f * static_cast<float>(H));
  std::vector<float> acc(4 * static_cast<std::size_t>(W) * H, 0.0f);
  for (std::size_t k = 0; k < P.count; ++k) {
    const vec2 ndc = shade::surf4_ndc(vec4(P.px[k], P.py[k], P.pz[k], P.pw[k]), U.view);
    if (!(ndc.x >= -1.0f && ndc.x <= 1.0f && ndc.y >= -1.0f && ndc.y <= 1.0f)) continue;
    const vec2 win = shade::surf4_window(ndc, half);
    const vec4 v1(P.ax[k], P.ay[k], P.az[k], P.aw[k]), v2(P.bx[k], P.by[k], P.bz[k], P.bw[k]);
    const vec4 cov = shade::surf4_surfel_covariance(v1, v2, st.surfel_scale * in.radius[k], U.view, half);
    const vec4 conic = shade::surf4_surfel_conic(cov, in.weight[k]);
    const vec4 base = shade::surf4_point_colour(P.t[k], U.shading, U.colormap);
    const vec4 c = shade::surf4_shade_base(v1, v2, vec4(base.x, base.y, base.z, 1.0f), P.d[k], U.shading);
    const float col[4] = {c.x, c.y, c.z, 1.0f};
    // q < 4 lies within 2·√Vxx, 2·√Vyy of the centre: two pixels more on each side.
    const int xc = static_cast<int>(win.x), yc = static_cast<int>(win.y);
    const int hx = static_cast<int>(2.0f * std::sqrt(cov.x)) + 2, hy = static_cast<int>(2.0f * std::sqrt(cov.z)) + 2;
    for (int y = std::max(0, yc - hy); y < std::min(H, yc + hy + 1); ++y)
      for (int x = std::max(0, xc - hx); x < std::min(W, xc + hx + 1); ++x) {
        const float w = shade::surf4_surfel_weight(
            vec2((static_cast<float>(x) + 0.5f) - win.x, (static_cast<float>(y) + 0.5f) - win.y), conic);
        if (!(w > 0.0f)) continue;
        float* a = acc.data() + 4 * (static_cast<std::size_t>(y) * W + x);
        for (int ch = 0; ch < 4; ++ch) {
          switch (st.composite) {
            case Composite::Mean:
            case Composite::Add: a[ch] = a[ch] + w * col[ch]; break;
            case Composite::Over: a[ch] = col[ch]; break;
            case Composite::Max: a[ch] = a[ch] < col[ch] ? col[ch] : a[ch]; break;
          }
        }
      }
  }
  Image image = Image::make(W, H, st.format);
  render::resolve_accumulation(acc.data(), st.composite, st.exposure, st.background, image);
  return image;
}

TEST(SurfelReplay, MatchesThePixelByPixelDefinitionBitForBit) {
  struct Case {
    int w, h;
    float scale, zoom;  // surfel scale (footprint size), view zoom
    std::size_t points;
  };
  // Small footprints (the branch-free path), large ones (the general block tiling), odd sizes,
  // several bands, and surfaces cut by every edge of the image.
  const Case cases[] = {{211, 150, 3.0f, 1.0f, 20000}, {300, 97, 3.0f, 1.7f, 12000}, {160, 333, 8.0f, 1.3f, 3000},
                        {1030, 70, 1.0f, 2.5f, 40000}, {64, 64, 8.0f, 3.0f, 800}};
  for (const Case& c : cases) {
    PointSet ps;
    const SplatPoints P = torus_points(c.points, 7 + c.points, &ps);
    const FrameUniforms U = torus_uniforms(ps, c.w, c.h, c.zoom);
    for (Composite mode : {Composite::Mean, Composite::Over, Composite::Add, Composite::Max}) {
      SplatSettings st;
      st.splat = SplatMode::Surfel;
      st.composite = mode;
      st.surfel_scale = c.scale;
      st.format = Image::Format::RGBAF32;
      st.background = {0.1f, 0.2f, 0.3f, 1.0f};
      st.exposure = mode == Composite::Add ? 0.7f : st.exposure;  // add's automatic exposure sums by bands
      Splatter splatter(2);
      const Image got = splatter.render(P, U, st);
      const Image want = reference(P, U, st);
      ASSERT_EQ(got.rgbaf.size(), want.rgbaf.size());
      std::size_t covered = 0, differ = 0;
      for (std::size_t p = 0; p < want.pixels(); ++p) {
        covered += want.rgbaf[4 * p] != st.background[0] || want.rgbaf[4 * p + 2] != st.background[2];
        differ += std::memcmp(&got.rgbaf[4 * p], &want.rgbaf[4 * p], 4 * sizeof(float)) != 0;
      }
      EXPECT_GT(covered, want.pixels() / 20) << c.w << "x" << c.h << " " << composite_name(mode);
      EXPECT_EQ(differ, 0u) << c.w << "x" << c.h << " scale " << c.scale << " zoom " << c.zoom << " "
                            << composite_name(mode);
    }
  }
}

}  // namespace
}  // namespace surf4
