// The splatter against GL's rules: where single points land (snapping, integer and half-way
// ties, sizes, clipping), what each compositing mode computes, and identical images for any
// thread count.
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

// Pixels whose red channel differs from the background's.
std::vector<std::pair<int, int>> lit(const Image& im) {
  std::vector<std::pair<int, int>> out;
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x)
      if (im.channel(x, y, 0) > 0.0f) out.emplace_back(x, y);
  return out;
}

std::vector<std::pair<int, int>> block(int x0, int y0, int s) {
  std::vector<std::pair<int, int>> out;
  for (int y = y0; y < y0 + s; ++y)
    for (int x = x0; x < x0 + s; ++x) out.emplace_back(x, y);
  return out;
}

TEST(SplatterPointRule, FirstCoveredPixel) {
  // Size 1: pixel i is covered when i + ½ lies in [xs − ½, xs + ½).
  EXPECT_EQ(first_covered_pixel(3.0f, 1), 2);    // exact integer: the centre 2.5 is in [2.5, 3.5)
  EXPECT_EQ(first_covered_pixel(3.5f, 1), 3);    // half-way: centre 3.5 in [3, 4)
  EXPECT_EQ(first_covered_pixel(3.25f, 1), 3);
  EXPECT_EQ(first_covered_pixel(2.999f, 1), 2);  // below the integer
  // Snapping to 1/256: 3 + 0.5/256 is a tie that rounds to even (768), 3 + 0.7/256 rounds up.
  EXPECT_EQ(first_covered_pixel(3.0f + 0.5f / 256.0f, 1), 2);
  EXPECT_EQ(first_covered_pixel(3.0f + 0.7f / 256.0f, 1), 3);
  EXPECT_EQ(first_covered_pixel(3.0f - 0.3f / 256.0f, 1), 2);  // snaps up to exactly 3
  // Size 2 at 3.0 covers centres 2.5, 3.5; size 3 at 3.5 covers 2.5, 3.5, 4.5.
  EXPECT_EQ(first_covered_pixel(3.0f, 2), 2);
  EXPECT_EQ(first_covered_pixel(3.5f, 2), 2);
  EXPECT_EQ(first_covered_pixel(3.5f, 3), 2);
  EXPECT_EQ(first_covered_pixel(3.0f, 3), 1);  // [1.5, 4.5): centres 1.5, 2.5, 3.5
  EXPECT_EQ(first_covered_pixel(0.0f, 1), -1);
}

TEST(SplatterPointRule, SinglePointsLandWhereGLDraws) {
  struct Case {
    float wx, wy;
    int size, x0, y0;
  };
  const Case cases[] = {
      {3.0f, 5.0f, 1, 2, 4}, {3.5f, 5.5f, 1, 3, 5}, {3.25f, 4.75f, 1, 3, 4},
      {3.0f, 5.0f, 2, 2, 4}, {3.5f, 5.5f, 3, 2, 4}, {8.0f, 8.0f, 4, 6, 6},
  };
  for (const Case& c : cases) {
    Scene2D s{16, 16, {{Scene2D::ndc(c.wx, 16), Scene2D::ndc(c.wy, 16)}}, {}};
    SplatSettings st;
    st.point_size = c.size;
    EXPECT_EQ(lit(render(s, st)), block(c.x0, c.y0, c.size)) << c.wx << "," << c.wy << " size " << c.size;
  }
}

TEST(SplatterPointRule, OriginIsBottomLeft) {
  Scene2D s{8, 8, {{Scene2D::ndc(0.5f, 8), Scene2D::ndc(7.5f, 8)}}, {}};  // left, top
  EXPECT_EQ(lit(render(s)), (std::vector<std::pair<int, int>>{{0, 7}}));
}

TEST(SplatterPointRule, ClippedByCentreAndByTheImage) {
  // Centre outside the clip volume: discarded even when its square would reach inside.
  Scene2D out{16, 16, {{1.01f, 0.0f}}, {}};
  SplatSettings big;
  big.point_size = 8;
  EXPECT_TRUE(lit(render(out, big)).empty());
  // Centre exactly on the right edge (NDC 1): a size-1 point covers the last column.
  Scene2D edge{16, 16, {{1.0f, Scene2D::ndc(8.5f, 16)}}, {}};
  EXPECT_EQ(lit(render(edge)), (std::vector<std::pair<int, int>>{{15, 8}}));
  // A size-4 point at the corner keeps only its pixels inside the image.
  Scene2D corner{16, 16, {{-1.0f, -1.0f}}, {}};
  SplatSettings four;
  four.point_size = 4;
  EXPECT_EQ(lit(render(corner, four)), block(0, 0, 2));
  // A point on the bottom edge (window y = 0) covers row −1 only: nothing drawn.
  Scene2D bottom{16, 16, {{0.0f, -1.0f}}, {}};
  EXPECT_TRUE(lit(render(bottom)).empty());
}

TEST(SplatterPointRule, PointsStraddlingBandsAreWhole) {
  // A wide image has 16-row bands; a size-3 point centred on row boundary 16 spans two bands.
  Scene2D s{4096, 32, {{Scene2D::ndc(100.0f, 4096), Scene2D::ndc(16.0f, 32)}}, {}};
  SplatSettings st;
  st.point_size = 3;
  EXPECT_EQ(lit(render(s, st)), block(98, 14, 3));
}

TEST(SplatterComposite, OverTheLastPointWins) {
  const float x = Scene2D::ndc(2.5f, 8), y = Scene2D::ndc(2.5f, 8);
  Scene2D s{8, 8, {{x, y}, {x, y}}, {0.25f, 0.75f}};
  SplatSettings st;
  st.format = Image::Format::RGBAF32;
  const Image a = render(s, st);
  EXPECT_NEAR(a.channel(2, 2, 0), 0.75f, 1e-6f);
  std::swap(s.t[0], s.t[1]);
  EXPECT_NEAR(render(s, st).channel(2, 2, 0), 0.25f, 1e-6f);
  EXPECT_EQ(a.channel(2, 2, 3), 1.0f);
  EXPECT_EQ(a.channel(0, 0, 0), 0.0f);  // background
}

TEST(SplatterComposite, AddSumsThenToneMaps) {
  const float x = Scene2D::ndc(2.5f, 8), y = Scene2D::ndc(2.5f, 8);
  Scene2D s{8, 8, {{x, y}, {x, y}, {x, y}}, {0.25f, 0.5f, 0.75f}};
  SplatSettings st;
  st.composite = Composite::Add;
  st.format = Image::Format::RGBAF32;
  st.exposure = 0.5f;
  const Image im = render(s, st);
  EXPECT_NEAR(im.channel(2, 2, 1), 1.0 - std::exp(-0.5 * 1.5), 2e-6);
  st.exposure = 0.0f;  // automatic: the one covered pixel's sum maps to 1 − 1/e
  EXPECT_NEAR(render(s, st).channel(2, 2, 1), 1.0 - std::exp(-1.0), 2e-6);
  st.background = {0.1f, 0.2f, 0.3f, 1.0f};
  EXPECT_NEAR(render(s, st).channel(5, 5, 2), 0.3f, 1e-7f);
}

TEST(SplatterComposite, MaxPerChannel) {
  const float x = Scene2D::ndc(2.5f, 8), y = Scene2D::ndc(2.5f, 8);
  // hsv over [0, 1]: t = 0 is red (1,0,0), t = 1/3 is green (0,1,0).
  Scene2D s{8, 8, {{x, y}, {x, y}}, {0.0f, 1.0f / 3.0f}};
  SplatSettings st;
  st.composite = Composite::Max;
  st.format = Image::Format::RGBAF32;
  const Image im = render(s, st, 2, "hsv");
  EXPECT_NEAR(im.channel(2, 2, 0), 1.0f, 1e-6f);
  EXPECT_NEAR(im.channel(2, 2, 1), 1.0f, 1e-6f);
  EXPECT_NEAR(im.channel(2, 2, 2), 0.0f, 1e-6f);
  // Over would have kept only the green one.
  st.composite = Composite::Over;
  EXPECT_NEAR(render(s, st, 2, "hsv").channel(2, 2, 0), 0.0f, 1e-6f);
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

// Renderer's two halves: upload keeps the points, draw_into renders them as render_into does.
TEST(SplatterRenderer, UploadThenDrawIntoIsRenderInto) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  Scene2D s{48, 40, {}, {}};
  for (int i = 0; i < 3000; ++i) {
    s.xy.push_back({u(rng), u(rng)});
    s.t.push_back(0.5f + 0.5f * u(rng));
  }
  const PointSet ps = s.points();
  const SplatPoints sp = make_splat_points(ps, s.t, {});
  View v;
  v.width = 48, v.height = 40;
  FrameUniforms fu = frame_uniforms(v, shade::Illumination{0.0, 1.0, 1.0, 1.0}, *shade::find_colormap("viridis"), 0.0, 1.0);
  fu.view.ndc_scale = shade::vec2(1.0f, 1.0f);
  Splatter splatter(2);
  Renderer& renderer = splatter;
  EXPECT_EQ(renderer.name(), "raster");
  EXPECT_TRUE(renderer.concurrent_instances());
  for (Composite mode : {Composite::Over, Composite::Add, Composite::Max}) {
    SplatSettings st;
    st.composite = mode;
    st.point_size = 2;
    Image direct, drawn;
    SplatStats a, b;
    renderer.render_into(sp, fu, st, direct, &a);
    renderer.upload(sp);
    renderer.draw_into(fu, st, drawn, &b);
    EXPECT_EQ(direct.rgba8, drawn.rgba8) << composite_name(mode);
    EXPECT_EQ(a.drawn, b.drawn);
  }
}

TEST(SplatterDeterminism, OverMatchesASequentialReference) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  Scene2D s{40, 30, {}, {}};
  for (int i = 0; i < 40000; ++i) {
    s.xy.push_back({u(rng), u(rng)});
    s.t.push_back(0.5f + 0.5f * u(rng));
  }
  SplatSettings st;
  st.format = Image::Format::RGBAF32;
  const Image im = render(s, st, 8);
  // Reference: draw every point in order with the rule, last write wins (t is the gray level).
  std::vector<float> ref(40 * 30, 0.0f);
  for (std::size_t i = 0; i < s.xy.size(); ++i) {
    const float wx = s.xy[i][0] * 20.0f + 20.0f, wy = s.xy[i][1] * 15.0f + 15.0f;
    const int x = first_covered_pixel(wx, 1), y = first_covered_pixel(wy, 1);
    if (x >= 0 && x < 40 && y >= 0 && y < 30) ref[y * 40 + x] = s.t[i];
  }
  for (int y = 0; y < 30; ++y)
    for (int x = 0; x < 40; ++x) ASSERT_NEAR(im.channel(x, y, 0), ref[y * 40 + x], 1e-6f) << x << "," << y;
}

}  // namespace
}  // namespace surf4
