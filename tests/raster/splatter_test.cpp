// What only the splatter promises: identical images for any thread count, and a reused splatter
// that follows colormap and range changes. The Renderer contract (point rule, compositing,
// backgrounds, upload/draw, refusals) is checked on every backend by the conformance suite
// (tests/support/renderer_conformance.h, instantiated in renderer_conformance_test.cpp).
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "core/shade/colormap.h"
#include "raster/splatter.h"

namespace surf4 {
namespace {

// Points whose NDC is (x, y) itself: identity view rows, centre 0, NDC scale 1.
struct Scene2D {
  int width, height;
  std::vector<std::array<float, 2>> xy;  // NDC positions, in buffer order
  std::vector<float> t;                  // transfer values

  PointSet points() const {
    PointSet ps;
    for (auto& p : xy) {
      // Frame = the screen plane: Is = 1, fs = 1, so I = min(1, Ia + 1) = 1 and the colour is g(t).
      const float rec[12] = {p[0], p[1], 0, 0, 1, 0, 0, 0, 0, 1, 0, 0};
      ps.data.insert(ps.data.end(), rec, rec + 12);
    }
    return ps;
  }
  FrameUniforms uniforms(const char* colormap = "gray") const {
    View v;
    v.width = width;
    v.height = height;
    FrameUniforms u = frame_uniforms(v, shade::Illumination{0.0, 1.0, 1.0, 1.0}, *shade::find_colormap(colormap), 0.0, 1.0);
    u.view.ndc_scale = shade::vec2(1.0f, 1.0f);
    return u;
  }
  // NDC for a window coordinate w on an axis of n pixels (exact for these small powers of two).
  static float ndc(float w, int n) { return (w - 0.5f * n) / (0.5f * n); }
};

Image render(const Scene2D& s, SplatSettings st = {}, int threads = 2, const char* colormap = "gray") {
  const PointSet ps = s.points();
  std::vector<float> t = s.t;
  if (t.empty()) t.assign(s.xy.size(), 1.0f);
  const SplatPoints sp = make_splat_points(ps, t, {});
  Splatter splatter(threads);
  return splatter.render(sp, s.uniforms(colormap), st);
}

TEST(SplatterDeterminism, SameImageForAnyThreadCount) {
  // Many points on few pixels so that order matters for over and add; more than one chunk.
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  Scene2D s{96, 64, {}, {}};
  for (int i = 0; i < 100000; ++i) {
    s.xy.push_back({u(rng), u(rng)});
    s.t.push_back(0.5f + 0.5f * u(rng));
  }
  for (Composite mode : {Composite::Over, Composite::Add, Composite::Max})
    for (int size : {1, 3})
      for (Image::Format f : {Image::Format::RGBA8, Image::Format::RGBAF32}) {
        SplatSettings st;
        st.composite = mode;
        st.point_size = size;
        st.format = f;
        const Image one = render(s, st, 1, "viridis");
        for (int threads : {2, 8}) {
          const Image many = render(s, st, threads, "viridis");
          EXPECT_EQ(one.rgba8, many.rgba8) << composite_name(mode) << " size " << size << " threads " << threads;
          EXPECT_EQ(one.rgbaf, many.rgbaf) << composite_name(mode) << " size " << size << " threads " << threads;
        }
      }
}

TEST(SplatterDeterminism, ReusedSplatterFollowsColormapAndRangeChanges) {
  // The splatter caches each point's T(p); a new colormap or range must not reuse it.
  std::mt19937 rng(2);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  Scene2D s{64, 64, {}, {}};
  for (int i = 0; i < 5000; ++i) {
    s.xy.push_back({u(rng), u(rng)});
    s.t.push_back(0.5f + 0.5f * u(rng));
  }
  const PointSet ps = s.points();
  const SplatPoints sp = make_splat_points(ps, s.t, {});
  Splatter reused(2);
  for (const char* map : {"viridis", "magma", "viridis"})
    for (double hi : {1.0, 2.0}) {
      View v;
      v.width = v.height = 64;
      FrameUniforms fu = frame_uniforms(v, shade::Illumination{0.0, 1.0, 1.0, 1.0}, *shade::find_colormap(map), 0.0, hi);
      fu.view.ndc_scale = shade::vec2(1.0f, 1.0f);
      Splatter fresh(2);
      EXPECT_EQ(reused.render(sp, fu, {}).rgba8, fresh.render(sp, fu, {}).rgba8) << map << " " << hi;
    }
}

}  // namespace
}  // namespace surf4
