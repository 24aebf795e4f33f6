// The Renderer contract (core/render/renderer.h, docs/DESIGN.md §5), written once and run on
// every backend: where single points land under GL's point rule, what each compositing mode
// computes, the background in every mode and format, an empty point set, upload + draw_into
// equals render_into, and what every backend refuses. Each test checks a backend against the
// definition, not against another backend (tests/gl compares the backends with each other).
//
// A backend folder instantiates the suite once per backend it provides, e.g.
//
//   INSTANTIATE_TEST_SUITE_P(Raster, RendererConformance,
//                            ::testing::Values(RendererBackend{"raster", [] { return ...; }}),
//                            renderer_backend_name);
//
// (tests/raster/renderer_conformance_test.cpp, tests/gl/renderer_conformance_test.cpp). A
// backend whose factory throws GlUnavailable (EGL without a GPU) skips every test.
// Include this header from one .cpp per test executable.
#pragma once

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <functional>
#include <memory>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "core/render/point_rule.h"
#include "core/render/renderer.h"
#include "gl/gl_renderer.h"
#include "tests/support/window_points.h"

namespace surf4::test {

// One backend under test.
struct RendererBackend {
  std::string name;                                  // in the test names: raster, gl_osmesa, ...
  std::function<std::unique_ptr<Renderer>()> make;   // may throw GlUnavailable: the tests skip
  std::string renderer_name;                         // what Renderer::name() says ("raster", "gl")
  bool concurrent_instances;                         // what Renderer::concurrent_instances() says
};

// What gtest prints for a parameter (instead of its bytes).
inline void PrintTo(const RendererBackend& b, std::ostream* os) { *os << b.name; }

inline std::string renderer_backend_name(const ::testing::TestParamInfo<RendererBackend>& info) {
  return info.param.name;
}

class RendererConformance : public ::testing::TestWithParam<RendererBackend> {
 protected:
  void SetUp() override {
    try {
      renderer_ = GetParam().make();
    } catch (const GlUnavailable& e) {
      GTEST_SKIP() << GetParam().name << " is not available on this machine: " << e.what();
    }
    ASSERT_NE(renderer_, nullptr);
  }
  Renderer& r() { return *renderer_; }
  Image render(const WindowPoints& wp, const SplatSettings& st, const char* colormap = "gray",
               SplatStats* stats = nullptr) {
    return r().render(wp.points(), wp.uniforms(colormap), st, stats);
  }

  static SplatSettings settings(int size = 1, Composite mode = Composite::Over,
                                Image::Format format = Image::Format::RGBA8) {
    SplatSettings s;
    s.point_size = size;
    s.composite = mode;
    s.format = format;
    return s;
  }
  // Pixels whose red channel differs from the (black) background's, bottom row first.
  static std::vector<std::pair<int, int>> lit(const Image& im) {
    std::vector<std::pair<int, int>> out;
    for (int y = 0; y < im.height; ++y)
      for (int x = 0; x < im.width; ++x)
        if (im.channel(x, y, 0) > 0.0f) out.emplace_back(x, y);
    return out;
  }
  static std::vector<std::pair<int, int>> block(int x0, int y0, int s) {
    std::vector<std::pair<int, int>> out;
    for (int y = y0; y < y0 + s; ++y)
      for (int x = x0; x < x0 + s; ++x) out.emplace_back(x, y);
    return out;
  }

 private:
  std::unique_ptr<Renderer> renderer_;
};

TEST_P(RendererConformance, SaysWhatItIs) {
  EXPECT_EQ(r().name(), GetParam().renderer_name);
  EXPECT_EQ(r().concurrent_instances(), GetParam().concurrent_instances);
  EXPECT_FALSE(r().description().empty());
  EXPECT_GE(r().threads(), 0);
}

// ---- GL's point rule (docs/DESIGN.md §5): snap to 1/256, pixel i covered when i + ½ lies in
// [x − s/2, x + s/2), origin at the bottom left, clipped by the centre.

TEST_P(RendererConformance, SinglePointsLandWhereGLDraws) {
  struct Case {
    float wx, wy;
    int size, x0, y0;
  };
  const Case cases[] = {
      {3.0f, 5.0f, 1, 2, 4}, {3.5f, 5.5f, 1, 3, 5}, {3.25f, 4.75f, 1, 3, 4},
      {3.0f, 5.0f, 2, 2, 4}, {3.5f, 5.5f, 3, 2, 4}, {8.0f, 8.0f, 4, 6, 6},
      {3.0f + 0.7f / 256.0f, 5.0f - 0.3f / 256.0f, 1, 3, 4},  // snapped up: 3 + 1/256 and exactly 5
  };
  for (const Case& c : cases) {
    WindowPoints wp{16, 16, {}, {}};
    wp.add(c.wx, c.wy);
    SplatStats stats;
    EXPECT_EQ(lit(render(wp, settings(c.size), "gray", &stats)), block(c.x0, c.y0, c.size))
        << c.wx << "," << c.wy << " size " << c.size;
    EXPECT_EQ(stats.drawn, 1u);
  }
}

TEST_P(RendererConformance, OriginIsBottomLeft) {
  WindowPoints wp{8, 8, {}, {}};
  wp.add(0.5f, 7.5f);  // left, top
  EXPECT_EQ(lit(render(wp, settings())), (std::vector<std::pair<int, int>>{{0, 7}}));
}

TEST_P(RendererConformance, ClippedByCentreAndByTheImage) {
  // Centre outside the clip volume: discarded even when its square would reach inside.
  WindowPoints out{16, 16, {}, {}};
  out.add_ndc(1.01f, 0.0f);
  SplatStats stats;
  EXPECT_TRUE(lit(render(out, settings(8), "gray", &stats)).empty());
  EXPECT_EQ(stats.drawn, 0u);
  // Centre exactly on the right edge (NDC 1): a size-1 point covers the last column.
  WindowPoints edge{16, 16, {}, {}};
  edge.add(16.0f, 8.5f);
  EXPECT_EQ(lit(render(edge, settings())), (std::vector<std::pair<int, int>>{{15, 8}}));
  // A size-4 point at the corner keeps only its pixels inside the image.
  WindowPoints corner{16, 16, {}, {}};
  corner.add(0.0f, 0.0f);
  EXPECT_EQ(lit(render(corner, settings(4), "gray", &stats)), block(0, 0, 2));
  EXPECT_EQ(stats.drawn, 1u);
  // A point on the bottom edge (window y = 0) covers row −1 only: nothing drawn.
  WindowPoints bottom{16, 16, {}, {}};
  bottom.add(8.0f, 0.0f);
  EXPECT_TRUE(lit(render(bottom, settings())).empty());
}

TEST_P(RendererConformance, PointsStraddlingBandsAreWhole) {
  // A wide image; a size-3 point centred on row 16 spans rows 14..16 (the splatter's bands of
  // 16 rows meet there).
  WindowPoints wp{4096, 32, {}, {}};
  wp.add(100.0f, 16.0f);
  EXPECT_EQ(lit(render(wp, settings(3))), block(98, 14, 3));
}

// ---- Compositing (docs/DESIGN.md §5), against the definitions.

TEST_P(RendererConformance, OverTheLastPointInBufferOrderWins) {
  WindowPoints wp{8, 8, {}, {}};
  for (float t : {0.25f, 1.0f, 0.75f}) wp.add(2.5f, 2.5f, t);
  const Image a = render(wp, settings(1, Composite::Over, Image::Format::RGBAF32));
  EXPECT_NEAR(a.channel(2, 2, 0), 0.75f, 1e-6f);
  EXPECT_EQ(a.channel(2, 2, 3), 1.0f);
  EXPECT_EQ(a.channel(0, 0, 0), 0.0f);  // background
  std::swap(wp.t[1], wp.t[2]);
  EXPECT_NEAR(render(wp, settings(1, Composite::Over, Image::Format::RGBAF32)).channel(2, 2, 0), 1.0f, 1e-6f);
  // 8-bit: the same, quantised (0.25 → 63.75: 64).
  std::swap(wp.t[0], wp.t[2]);
  EXPECT_EQ(render(wp, settings()).channel(2, 2, 0), 64.0f / 255);
}

TEST_P(RendererConformance, OverMatchesASequentialReference) {
  // Many points on few pixels: draw each in order with the rule, last write wins (t is the gray level).
  const WindowPoints wp = random_points(40, 30, 40000, 4);
  const Image im = render(wp, settings(1, Composite::Over, Image::Format::RGBAF32));
  std::vector<float> ref(40 * 30, 0.0f);
  for (std::size_t i = 0; i < wp.window.size(); ++i) {
    const float wx = wp.ndc_x(wp.window[i][0]) * 20.0f + 20.0f, wy = wp.ndc_y(wp.window[i][1]) * 15.0f + 15.0f;
    const int x = first_covered_pixel(wx, 1), y = first_covered_pixel(wy, 1);
    if (x >= 0 && x < 40 && y >= 0 && y < 30) ref[y * 40 + x] = wp.t[i];
  }
  for (int y = 0; y < 30; ++y)
    for (int x = 0; x < 40; ++x) ASSERT_NEAR(im.channel(x, y, 0), ref[y * 40 + x], 1e-6f) << x << "," << y;
}

TEST_P(RendererConformance, AddSumsThenToneMaps) {
  WindowPoints wp{16, 16, {}, {}};
  for (float t : {0.25f, 0.5f, 0.125f}) wp.add(8.5f, 8.5f, t);
  wp.add(2.5f, 2.5f, 0.5f);
  SplatSettings st = settings(1, Composite::Add, Image::Format::RGBAF32);
  st.exposure = 2.0f;
  const Image im = render(wp, st);
  EXPECT_NEAR(im.channel(8, 8, 1), 1.0 - std::exp(-2.0 * 0.875), 2e-6);
  EXPECT_NEAR(im.channel(2, 2, 1), 1.0 - std::exp(-2.0 * 0.5), 2e-6);
  // Automatic exposure: k = 1/(mean over covered pixels of the largest channel) = 1/0.6875.
  st.exposure = 0.0f;
  const Image automatic = render(wp, st);
  EXPECT_NEAR(automatic.channel(8, 8, 0), 1.0 - std::exp(-0.875 / 0.6875), 2e-6);
  EXPECT_NEAR(automatic.channel(2, 2, 0), 1.0 - std::exp(-0.5 / 0.6875), 2e-6);
  // One covered pixel: its sum maps to 1 − 1/e.
  WindowPoints one{8, 8, {}, {}};
  for (float t : {0.25f, 0.5f, 0.75f}) one.add(2.5f, 2.5f, t);
  EXPECT_NEAR(render(one, st).channel(2, 2, 1), 1.0 - std::exp(-1.0), 2e-6);
}

TEST_P(RendererConformance, MaxPerChannel) {
  // hsv over [0, 1]: t = 0 is red (1,0,0), t = 1/3 is green (0,1,0).
  WindowPoints wp{8, 8, {}, {}};
  wp.add(2.5f, 2.5f, 0.0f);
  wp.add(2.5f, 2.5f, 1.0f / 3.0f);
  const Image im = render(wp, settings(1, Composite::Max, Image::Format::RGBAF32), "hsv");
  EXPECT_NEAR(im.channel(2, 2, 0), 1.0f, 1e-6f);
  EXPECT_NEAR(im.channel(2, 2, 1), 1.0f, 1e-6f);
  EXPECT_NEAR(im.channel(2, 2, 2), 0.0f, 1e-6f);
  // Over would have kept only the green one.
  EXPECT_NEAR(render(wp, settings(1, Composite::Over, Image::Format::RGBAF32), "hsv").channel(2, 2, 0), 0.0f, 1e-6f);
  // Gray levels: the largest wins whatever the order.
  WindowPoints gray{8, 8, {}, {}};
  for (float t : {0.25f, 0.75f, 0.5f}) gray.add(2.5f, 2.5f, t);
  EXPECT_FLOAT_EQ(render(gray, settings(1, Composite::Max, Image::Format::RGBAF32)).channel(2, 2, 2), 0.75f);
}

TEST_P(RendererConformance, BackgroundWhereNoPointLandsInEveryModeAndFormat) {
  WindowPoints wp{16, 16, {}, {}};
  wp.add(8.5f, 8.5f, 1.0f);
  const float bg[4] = {0.2f, 0.4f, 0.6f, 1.0f}, bg8[4] = {51.0f / 255, 102.0f / 255, 153.0f / 255, 1.0f};
  for (Composite mode : {Composite::Over, Composite::Add, Composite::Max})
    for (Image::Format f : {Image::Format::RGBA8, Image::Format::RGBAF32}) {
      SplatSettings st = settings(1, mode, f);
      st.background = {bg[0], bg[1], bg[2], bg[3]};
      const Image im = render(wp, st);
      for (int y : {0, 7, 15})
        for (int x : {0, 9, 15})
          for (int c = 0; c < 4; ++c) {
            if (f == Image::Format::RGBA8)
              EXPECT_EQ(im.channel(x, y, c), bg8[c]) << composite_name(mode) << " 8-bit c " << c;
            else
              EXPECT_NEAR(im.channel(x, y, c), bg[c], 1e-7f) << composite_name(mode) << " float c " << c;
          }
      EXPECT_GT(im.channel(8, 8, 0), 0.5f) << composite_name(mode);
    }
  // A transparent background stays transparent where nothing lands.
  SplatSettings clear = settings();
  clear.background = {0.0f, 0.0f, 0.0f, 0.0f};
  const Image im = render(wp, clear);
  EXPECT_EQ(im.channel(0, 0, 3), 0.0f);
  EXPECT_EQ(im.channel(8, 8, 3), 1.0f);
}

TEST_P(RendererConformance, EmptyPointSetGivesTheBackground) {
  const WindowPoints wp{8, 8, {}, {}};
  for (Composite mode : {Composite::Over, Composite::Add, Composite::Max}) {
    SplatSettings st = settings(1, mode);
    st.background = {1.0f, 0.0f, 0.0f, 1.0f};
    SplatStats stats;
    stats.drawn = 99;
    const Image im = render(wp, st, "gray", &stats);
    EXPECT_EQ(stats.drawn, 0u);
    ASSERT_EQ(im.width, 8);
    ASSERT_EQ(im.height, 8);
    for (int y = 0; y < 8; ++y)
      for (int x = 0; x < 8; ++x) {
        EXPECT_EQ(im.channel(x, y, 0), 1.0f) << composite_name(mode);
        EXPECT_EQ(im.channel(x, y, 1), 0.0f) << composite_name(mode);
      }
  }
}

// ---- The renderer's two halves: upload keeps the points, draw_into renders them as render_into does.

TEST_P(RendererConformance, UploadThenDrawIntoIsRenderInto) {
  const WindowPoints wp = random_points(48, 40, 3000, 3);
  const SplatPoints sp = wp.points();
  const FrameUniforms fu = wp.uniforms("viridis");
  for (Composite mode : {Composite::Over, Composite::Add, Composite::Max}) {
    const SplatSettings st = settings(2, mode);
    Image direct, drawn;
    SplatStats a, b;
    r().render_into(sp, fu, st, direct, &a);
    r().upload(sp);
    r().draw_into(fu, st, drawn, &b);
    EXPECT_EQ(direct.rgba8, drawn.rgba8) << composite_name(mode);
    EXPECT_EQ(a.drawn, b.drawn);
    EXPECT_GT(a.drawn, 2000u);
  }
}

TEST_P(RendererConformance, ReuseAcrossPointSetsSizesAndFormats) {
  const WindowPoints wp = random_points(64, 64, 4000, 5), other = random_points(100, 60, 2500, 6);
  const SplatPoints sp = wp.points(), osp = other.points();
  const SplatSettings st = settings(1, Composite::Add);
  const SplatSettings ost = settings(3, Composite::Over, Image::Format::RGBAF32);
  const Image expected = r().render(sp, wp.uniforms("viridis"), st);
  const Image other_expected = r().render(osp, other.uniforms("magma"), ost);
  // Another size, format and mode in between: nothing of that frame may leak into the next.
  r().upload(sp);
  Image scratch;
  r().draw_into(other.uniforms("magma"), ost, scratch);
  EXPECT_EQ(scratch.width, 100);
  EXPECT_EQ(scratch.height, 60);
  EXPECT_EQ(scratch.format, Image::Format::RGBAF32);
  Image im;
  r().draw_into(wp.uniforms("viridis"), st, im);
  EXPECT_EQ(im.rgba8, expected.rgba8);
  // render_into keeps the uploaded points only while the point set (its id) stays the same.
  r().render_into(osp, other.uniforms("magma"), ost, im);
  EXPECT_EQ(im.rgbaf, other_expected.rgbaf);
  r().render_into(sp, wp.uniforms("viridis"), st, im);
  EXPECT_EQ(im.rgba8, expected.rgba8);
}

TEST_P(RendererConformance, RefusesInvalidSettingsAndStillWorksAfterwards) {
  WindowPoints wp{8, 8, {}, {}};
  wp.add(4, 4);
  const SplatPoints sp = wp.points();
  EXPECT_THROW(r().render(sp, wp.uniforms(), settings(17)), std::invalid_argument);
  EXPECT_THROW(r().render(sp, wp.uniforms(), settings(0)), std::invalid_argument);
  FrameUniforms u = wp.uniforms();
  u.width = 0;
  EXPECT_THROW(r().render(sp, u, settings()), std::invalid_argument);
  u = wp.uniforms();
  u.height = 16385;
  EXPECT_THROW(r().render(sp, u, settings()), std::invalid_argument);
  u = wp.uniforms();
  u.colormap = nullptr;
  EXPECT_THROW(r().render(sp, u, settings()), std::invalid_argument);
  const Image im = r().render(sp, wp.uniforms(), settings());
  EXPECT_EQ(im.width, 8);
  EXPECT_EQ(lit(im), block(3, 3, 1));
}

}  // namespace surf4::test
