// The GL renderer on hand-built points: GL's point rule against the splatter's at every 1/512
// sub-pixel offset (ties included), clipping at the edges, what each compositing mode computes,
// backgrounds, and the renderer's contract (reuse, upload/draw, errors, the pasted source).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>

#include "gl/gl_program.h"
#include "gl/image_diff.h"
#include "gl/renderer_factory.h"
#include "raster/splatter.h"
#include "tests/gl/backend_scenes.h"

namespace surf4::test {
namespace {

// Points given by window coordinates on a W×H image: the view is the identity with NDC scale 1,
// so the position's x, y are the NDC. Frames lie in the screen plane (Is = fs = 1) and t picks a
// gray level, so a pixel's colour says which point it shows.
struct WindowPoints {
  int width, height;
  std::vector<std::array<float, 2>> window;
  std::vector<float> t;

  void add(float wx, float wy, float tv = 1.0f) {
    window.push_back({wx, wy});
    t.push_back(tv);
  }
  SplatPoints points() const {
    PointSet ps;
    for (const auto& w : window) {
      // NDC = (w − W/2)/(W/2): exact for the power-of-two sizes used with ties below.
      const float nx = (w[0] - 0.5f * width) / (0.5f * width), ny = (w[1] - 0.5f * height) / (0.5f * height);
      const float rec[12] = {nx, ny, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0};
      ps.data.insert(ps.data.end(), rec, rec + 12);
    }
    return make_splat_points(ps, t, {});
  }
  FrameUniforms uniforms() const {
    View v;
    v.width = width;
    v.height = height;
    FrameUniforms u = frame_uniforms(v, shade::Illumination{0.0, 1.0, 1.0, 1.0}, *shade::find_colormap("gray"), 0.0, 1.0);
    u.view.ndc_scale = shade::vec2(1.0f, 1.0f);
    return u;
  }
};

SplatSettings transparent(int size = 1, Composite mode = Composite::Over, Image::Format format = Image::Format::RGBA8) {
  SplatSettings s;
  s.point_size = size;
  s.composite = mode;
  s.format = format;
  s.background = {0.0f, 0.0f, 0.0f, 0.0f};
  return s;
}

void expect_same_images(const WindowPoints& wp, const SplatSettings& st, const char* what) {
  const SplatPoints sp = wp.points();
  const Image a = Splatter(1).render(sp, wp.uniforms(), st);
  const Image b = shared_gl().render(sp, wp.uniforms(), st);
  const ImageComparison c = compare_images(a, b);
  EXPECT_EQ(c.coverage_mismatch, 0u) << what << ", size " << st.point_size;
  EXPECT_EQ(c.max_error, 0.0) << what << ", size " << st.point_size;
  EXPECT_GT(c.lit_a, 0u) << what;
}

TEST(GlPointRule, EverySubpixelOffsetLandsWhereTheSplatterPutsIt) {
  // A grid of points, s + 1 pixels apart so none touch, each with its own x and y offsets
  // k/512 (k = 0..511 on each axis across the grid): integer positions, half-way points and the
  // 1/512 ties of the 1/256 snap all occur, for even and odd sizes.
  for (int s : {1, 2, 3, 4, 7, 16}) {
    WindowPoints wp{512, 512, {}, {}};
    const int n = (512 - 40) / (s + 1);
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n; ++b) {
        const float ox = static_cast<float>((a * 37 + b * 11) % 512) / 512.0f;
        const float oy = static_cast<float>((a * 5 + b * 29) % 512) / 512.0f;
        wp.add(20.0f + (s + 1) * a + ox, 20.0f + (s + 1) * b + oy, static_cast<float>((a + b) % 7 + 1) / 8.0f);
      }
    expect_same_images(wp, transparent(s), "sub-pixel grid");
  }
}

TEST(GlPointRule, ClippingByTheCentreAtTheImageEdges) {
  // Centres exactly on, just inside and just outside each edge: a point whose centre leaves
  // the clip volume is dropped whole (GL's rule, and the splatter's), even if it would cover pixels.
  for (int s : {1, 3, 8}) {
    WindowPoints wp{64, 64, {}, {}};
    const float eps = 1.0f / 1024.0f;
    for (float edge : {0.0f, 64.0f})
      for (float d : {-eps, 0.0f, eps})
        for (float along : {10.5f, 30.25f, 50.75f}) {
          wp.add(edge + d, along);
          wp.add(along, edge + d);
        }
    expect_same_images(wp, transparent(s), "edges");
  }
}

TEST(GlPointRule, NonPowerOfTwoImage) {
  // NDC → window is not exact here (W/2 = 250); the vertex shader's snap makes GL's viewport
  // arithmetic (FMA or not) irrelevant, so random positions land alike.
  WindowPoints wp{500, 300, {}, {}};
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> x(0.0f, 500.0f), y(0.0f, 300.0f), t(0.1f, 1.0f);
  for (int i = 0; i < 20000; ++i) wp.add(x(rng), y(rng), t(rng));
  for (int s : {1, 3}) expect_same_images(wp, transparent(s), "500x300 random");
}

// ---- Compositing semantics, against their definitions (docs/DESIGN.md §5), not against the splatter.

TEST(GlCompositing, OverKeepsTheLastPointInBufferOrder) {
  WindowPoints wp{16, 16, {}, {}};
  for (float t : {0.25f, 1.0f, 0.5f}) wp.add(8.5f, 8.5f, t);
  const Image im = shared_gl().render(wp.points(), wp.uniforms(), transparent());
  EXPECT_NEAR(im.channel(8, 8, 0), 0.5f, 1.0f / 255);  // 0.5 is an 8-bit tie: 127 or 128
  EXPECT_EQ(im.channel(8, 8, 3), 1.0f);
  EXPECT_EQ(im.channel(3, 3, 3), 0.0f);
}

TEST(GlCompositing, AddSumsThenTonemapsWithTheExposure) {
  WindowPoints wp{16, 16, {}, {}};
  for (float t : {0.25f, 0.5f, 0.125f}) wp.add(8.5f, 8.5f, t);
  wp.add(2.5f, 2.5f, 0.5f);
  SplatSettings st = transparent(1, Composite::Add, Image::Format::RGBAF32);
  st.exposure = 2.0f;
  const Image im = shared_gl().render(wp.points(), wp.uniforms(), st);
  EXPECT_NEAR(im.channel(8, 8, 1), 1.0 - std::exp(-2.0 * 0.875), 1e-6);
  EXPECT_NEAR(im.channel(2, 2, 1), 1.0 - std::exp(-2.0 * 0.5), 1e-6);
  // Automatic exposure: k = 1/(mean over covered pixels of the largest channel) = 1/0.6875.
  st.exposure = 0.0f;
  const Image automatic = shared_gl().render(wp.points(), wp.uniforms(), st);
  EXPECT_NEAR(automatic.channel(8, 8, 0), 1.0 - std::exp(-0.875 / 0.6875), 1e-6);
}

TEST(GlCompositing, MaxKeepsTheLargestPerChannel) {
  WindowPoints wp{16, 16, {}, {}};
  for (float t : {0.25f, 0.75f, 0.5f}) wp.add(8.5f, 8.5f, t);
  const Image im = shared_gl().render(wp.points(), wp.uniforms(), transparent(1, Composite::Max, Image::Format::RGBAF32));
  EXPECT_FLOAT_EQ(im.channel(8, 8, 2), 0.75f);
}

TEST(GlCompositing, BackgroundWhereNoPointLandsInEveryModeAndFormat) {
  WindowPoints wp{16, 16, {}, {}};
  wp.add(8.5f, 8.5f, 1.0f);
  for (Composite mode : {Composite::Over, Composite::Add, Composite::Max})
    for (Image::Format f : {Image::Format::RGBA8, Image::Format::RGBAF32}) {
      SplatSettings st = transparent(1, mode, f);
      st.background = {0.2f, 0.4f, 0.6f, 1.0f};
      const Image gl = shared_gl().render(wp.points(), wp.uniforms(), st);
      const Image raster = Splatter(1).render(wp.points(), wp.uniforms(), st);
      for (int c = 0; c < 4; ++c) EXPECT_EQ(gl.channel(0, 0, c), raster.channel(0, 0, c)) << composite_name(mode) << " c " << c;
      EXPECT_NEAR(gl.channel(0, 0, 1), 0.4f, 0.5f / 255);
      EXPECT_GT(gl.channel(8, 8, 0), 0.5f);
    }
}

// ---- The renderer's contract.

TEST(GlRenderer, IsAnOpenGl45CoreContextOnLlvmpipe) {
  const std::string d = shared_gl().description();
  EXPECT_NE(d.find("4.5"), std::string::npos) << d;
  EXPECT_NE(d.find("Core Profile"), std::string::npos) << d;
  EXPECT_EQ(shared_gl().kind(), GlContextKind::OSMesa);
  ASSERT_NE(std::getenv("MESA_SHADER_CACHE_DISABLE"), nullptr);
  EXPECT_STREQ(std::getenv("MESA_SHADER_CACHE_DISABLE"), "true");
}

TEST(GlRenderer, ShadersHoldTheSharedSourceVerbatim) {
  std::ifstream in(std::string(SURF4_SOURCE_DIR) + "/core/shade/shading.glsl");
  ASSERT_TRUE(in) << "core/shade/shading.glsl not found";
  std::stringstream text;
  text << in.rdbuf();
  ASSERT_GT(text.str().size(), 1000u);
  EXPECT_NE(gl::vertex_shader_source().find(text.str()), std::string::npos);
  EXPECT_NE(gl::fragment_shader_source().find(text.str()), std::string::npos);
}

TEST(GlRenderer, UploadThenDrawEqualsRenderAndReuseAcrossSizesAndFormats) {
  const PreparedScene p = prepare({.name = "reuse", .preset = "b", .composite = Composite::Add});
  GlRenderer fresh;
  const Image expected = fresh.render(p.points, p.uniforms, p.settings);
  GlRenderer r;
  Image im;
  r.upload(p.points);
  // Another size, format and mode in between: the framebuffer and blend state are rebuilt,
  // and nothing of that frame may leak into the next.
  const PreparedScene other = prepare({.name = "other", .preset = "d", .size = 100, .format = Image::Format::RGBAF32});
  Image scratch;
  r.draw_into(other.uniforms, other.settings, scratch);
  EXPECT_EQ(scratch.width, 100);
  EXPECT_EQ(scratch.format, Image::Format::RGBAF32);
  r.draw_into(p.uniforms, p.settings, im);
  EXPECT_EQ(im.rgba8, expected.rgba8);
  SplatStats st;
  r.render_into(p.points, p.uniforms, p.settings, im, &st);
  EXPECT_EQ(im.rgba8, expected.rgba8);
  // render_into keeps the uploaded points only while the point set (its id) stays the same.
  const Image other_fresh = fresh.render(other.points, other.uniforms, other.settings);
  EXPECT_EQ(r.render(other.points, other.uniforms, other.settings).rgbaf, other_fresh.rgbaf);
  EXPECT_EQ(r.render(p.points, p.uniforms, p.settings).rgba8, expected.rgba8);
  SplatStats raster;
  Splatter(2).render(p.points, p.uniforms, p.settings, &raster);
  EXPECT_EQ(st.drawn, raster.drawn);
}

TEST(GlRenderer, EmptyPointSetGivesTheBackground) {
  WindowPoints wp{8, 8, {}, {}};
  SplatSettings st;
  st.background = {1.0f, 0.0f, 0.0f, 1.0f};
  SplatStats stats;
  const Image im = shared_gl().render(wp.points(), wp.uniforms(), st, &stats);
  EXPECT_EQ(stats.drawn, 0u);
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) EXPECT_EQ(im.channel(x, y, 0), 1.0f);
}

TEST(GlRenderer, RefusesWhatTheSplatterRefuses) {
  WindowPoints wp{8, 8, {}, {}};
  wp.add(4, 4);
  const SplatPoints sp = wp.points();
  SplatSettings st;
  st.point_size = 17;
  EXPECT_THROW(shared_gl().render(sp, wp.uniforms(), st), std::invalid_argument);
  st.point_size = 0;
  EXPECT_THROW(shared_gl().render(sp, wp.uniforms(), st), std::invalid_argument);
  FrameUniforms u = wp.uniforms();
  u.width = 0;
  EXPECT_THROW(shared_gl().render(sp, u, SplatSettings{}), std::invalid_argument);
  u = wp.uniforms();
  u.colormap = nullptr;
  EXPECT_THROW(shared_gl().render(sp, u, SplatSettings{}), std::invalid_argument);
  // And still works afterwards.
  EXPECT_EQ(shared_gl().render(sp, wp.uniforms(), SplatSettings{}).width, 8);
}

TEST(GlRenderer, ContextNames) {
  EXPECT_EQ(parse_gl_context("osmesa"), GlContextKind::OSMesa);
  EXPECT_EQ(parse_gl_context("egl"), GlContextKind::Egl);
  EXPECT_FALSE(parse_gl_context("glx"));
  EXPECT_EQ(gl_context_name(GlContextKind::Egl), "egl");
}

// Backends by name, and make_renderer's two kinds behind the one interface.
TEST(RendererFactory, NamesAndKinds) {
  EXPECT_EQ(parse_backend("raster"), Backend::Raster);
  EXPECT_EQ(parse_backend("gl"), Backend::Gl);
  EXPECT_FALSE(parse_backend("GL").has_value());
  EXPECT_FALSE(parse_backend("").has_value());
  for (Backend b : {Backend::Raster, Backend::Gl}) EXPECT_EQ(parse_backend(backend_name(b)), b);
  const std::unique_ptr<Renderer> raster = make_renderer(Backend::Raster, GlContextKind::OSMesa, 2);
  EXPECT_EQ(raster->name(), "raster");
  EXPECT_EQ(raster->threads(), 2);
  const std::unique_ptr<Renderer> gl = make_renderer(Backend::Gl, GlContextKind::OSMesa);
  EXPECT_EQ(gl->name(), "gl");
  EXPECT_EQ(gl->threads(), 0);
  EXPECT_FALSE(gl->concurrent_instances());
  const PreparedScene p = prepare({.name = "factory", .preset = "b", .composite = Composite::Add});
  EXPECT_EQ(gl->render(p.points, p.uniforms, p.settings).rgba8, shared_gl().render(p.points, p.uniforms, p.settings).rgba8);
}

}  // namespace
}  // namespace surf4::test
