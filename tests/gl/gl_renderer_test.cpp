// What only the GL renderer promises, on hand-built points: GL's point rule against the
// splatter's at every 1/512 sub-pixel offset (ties included) and at the image edges, the
// context it runs on, the pasted shading source, backends by name. The Renderer contract
// (compositing, backgrounds, upload/draw, refusals) is checked on every backend by the
// conformance suite (tests/support/renderer_conformance.h, renderer_conformance_test.cpp).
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
#include "tests/support/window_points.h"

namespace surf4::test {
namespace {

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
