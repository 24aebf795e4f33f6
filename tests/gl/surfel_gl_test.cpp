// Surfels in the GL mirror (docs/DESIGN.md §5, "Surfels"; gl/README.md): the same scenes drawn
// by the splatter and by GL with surfel splats agree within the backends' tolerance (mean error
// <= 0.5/255, <= 0.5 % of pixels off by > 2/255, identical coverage), in every composite mode,
// and in float output bit for bit on llvmpipe.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <string>

#include "core/expr/compile.h"
#include "core/expr/presets.h"
#include "core/sample/sampler.h"
#include "gl/gl_renderer.h"
#include "gl/image_diff.h"
#include "gl/renderer_factory.h"
#include "core/render/surfel_lod.h"
#include "pipeline/scene_render.h"

namespace surf4 {
namespace {

const bool kShaderCacheOff = setenv("MESA_SHADER_CACHE_DISABLE", "true", 1) == 0;

struct SurfelScene {
  std::string name;
  std::string preset = "a";
  int depth = 18;
  Composite composite = Composite::Mean;
  float scale = kDefaultSurfelScale;
  int size = 256;
  Image::Format format = Image::Format::RGBA8;
  bool file_radius = false;  // give the points their own radii (a constant), as a point file may
  bool lod = false;          // thinned to the image's level of detail (core/render/surfel_lod.h)
};

const PointSet& sampled(const std::string& preset, int depth) {
  static std::map<std::pair<std::string, int>, PointSet> cache;
  auto it = cache.find({preset, depth});
  if (it == cache.end()) {
    SampleOptions opt;
    opt.depth = depth;
    it = cache.emplace(std::make_pair(preset, depth), sample(compile_map(find_preset(preset)->map), Box::cube(4, -2, 2), opt)).first;
  }
  return it->second;
}

struct Frame {
  SplatPoints points;
  FrameUniforms uniforms;
  SplatSettings settings;
};

Frame prepare(const SurfelScene& s) {
  PointSet ps = sampled(s.preset, s.depth);
  if (s.file_radius) ps.radius.assign(ps.size(), 0.01f);
  Scene scene;
  scene.preset = s.preset;
  scene.depth = s.depth;
  scene.angles = {30, 20, 40, 10, 25, 15};
  scene.width = scene.height = s.size;
  scene.boundary_distance = BoundaryMode::Box;
  scene.background = {0.0, 0.0, 0.0, 0.0};
  const SceneSurface surface{nullptr, [] { return Box::cube(4, -2, 2); }};
  PreparedScene p = prepare_scene(scene, ps, surface, s.format);
  Frame f;
  const View view = scene_view(scene, ps);
  if (s.lod) p.points = thin_surfels(p.points, lod_cell_side(p.points, world_per_pixel(view)));
  f.uniforms = p.uniforms(view);
  f.points = std::move(p.points);
  f.settings = p.settings;
  f.settings.splat = SplatMode::Surfel;
  f.settings.composite = s.composite;
  f.settings.surfel_scale = s.scale;
  return f;
}

GlRenderer& shared_gl() {
  static GlRenderer renderer(GlContextKind::OSMesa);
  return renderer;
}

std::string describe(const ImageComparison& c) {
  char b[256];
  std::snprintf(b, sizeof b, "mean %.4f/255, max %.2f/255, >2/255 %.3f %%, coverage mismatch %zu (lit %zu / %zu)",
                255 * c.mean_error, 255 * c.max_error, 100 * c.share_over_2, c.coverage_mismatch, c.lit_a, c.lit_b);
  return b;
}

std::vector<SurfelScene> suite() {
  return {
      {.name = "a_surfel_mean"},
      {.name = "a_surfel_over", .composite = Composite::Over},
      {.name = "a_surfel_add", .composite = Composite::Add},
      {.name = "a_surfel_max", .composite = Composite::Max},
      {.name = "d_surfel_mean_scale1", .preset = "d", .scale = 1.0f},
      {.name = "a_surfel_mean_scale2_1024", .scale = 2.0f, .size = 1024},
      {.name = "c_surfel_mean_512", .preset = "c", .size = 512},
      {.name = "b_surfel_mean_file_radius", .preset = "b", .file_radius = true},
      {.name = "a_surfel_mean_float", .format = Image::Format::RGBAF32},
      {.name = "a_surfel_mean_lod", .depth = 22, .lod = true},
      {.name = "b_surfel_mean_file_radius_lod", .preset = "b", .depth = 22, .file_radius = true, .lod = true},
  };
}

class SurfelBackends : public ::testing::TestWithParam<SurfelScene> {};

TEST_P(SurfelBackends, GlMatchesSplatter) {
  const Frame f = prepare(GetParam());
  const Image raster = make_renderer(Backend::Raster, GlContextKind::OSMesa, 2)->render(f.points, f.uniforms, f.settings);
  SplatStats gs, rs;
  const Image gl = shared_gl().render(f.points, f.uniforms, f.settings, &gs);
  make_renderer(Backend::Raster, GlContextKind::OSMesa, 2)->render(f.points, f.uniforms, f.settings, &rs);
  const ImageComparison c = compare_images(raster, gl);
  std::size_t bytes = 0;
  for (std::size_t i = 0; i < raster.rgba8.size(); ++i) bytes += raster.rgba8[i] != gl.rgba8[i];
  for (std::size_t i = 0; i < raster.rgbaf.size(); ++i) bytes += std::memcmp(&raster.rgbaf[i], &gl.rgbaf[i], 4) != 0;
  std::printf("[ scene    ] %-28s %7zu points: %s, %zu channel values differ\n", GetParam().name.c_str(), f.points.count,
              describe(c).c_str(), bytes);
  EXPECT_GT(c.lit_a, static_cast<std::size_t>(0.02 * c.width * c.height));
  EXPECT_EQ(c.coverage_mismatch, 0u) << describe(c);
  EXPECT_LE(c.mean_error, 0.5 / 255) << describe(c);
  EXPECT_LE(c.share_over_2, 0.005) << describe(c);
  EXPECT_EQ(gs.drawn, rs.drawn);
  if (GetParam().format == Image::Format::RGBAF32) {
    EXPECT_EQ(bytes, 0u) << "float output should be bit-identical on llvmpipe";
  }
}

INSTANTIATE_TEST_SUITE_P(Scenes, SurfelBackends, ::testing::ValuesIn(suite()),
                         [](const auto& info) { return info.param.name; });

// Point splats under mean (w = 1) match too.
TEST(SurfelBackendsPoint, PointMeanMatches) {
  Frame f = prepare({.name = "a_point_mean"});
  f.settings.splat = SplatMode::Point;
  const Image raster = make_renderer(Backend::Raster, GlContextKind::OSMesa, 2)->render(f.points, f.uniforms, f.settings);
  const Image gl = shared_gl().render(f.points, f.uniforms, f.settings);
  const ImageComparison c = compare_images(raster, gl);
  EXPECT_TRUE(within(c)) << describe(c);
}

}  // namespace
}  // namespace surf4
