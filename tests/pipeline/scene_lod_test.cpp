// render_scene (pipeline/scene_render.h) thins surfels to the image's level of detail
// (core/render/surfel_lod.h) unless the scene's surfel_lod is off: point splats are untouched bit
// for bit, and the thinned surfel picture has no holes and stays close to the full one.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>

#include "core/expr/compile.h"
#include "core/expr/presets.h"
#include "core/render/surfel_lod.h"
#include "core/sample/sampler.h"
#include "pipeline/scene_render.h"
#include "tests/support/image_metrics.h"

namespace {

using namespace surf4;

struct Fixture {
  PointSet ps;
  SceneSurface surface;
  Scene scene;
};

Fixture preset_a(int depth, int size) {
  Fixture f;
  SampleOptions o;
  o.depth = depth;
  f.ps = sample(compile_map(find_preset("a")->map), Box::cube(4, -2, 2), o);
  f.surface.map = [] { return compile_map(find_preset("a")->map); };
  f.surface.domain = [] { return Box::cube(4, -2, 2); };
  f.scene.preset = "a";
  f.scene.depth = depth;
  f.scene.width = f.scene.height = size;
  f.scene.boundary_distance = BoundaryMode::Box;
  f.scene.background = {0.0, 0.0, 0.0, 0.0};  // alpha marks coverage (tests/support/image_metrics.h)
  return f;
}

TEST(SceneLod, PointSplatsAreNotThinned) {
  Fixture f = preset_a(20, 256);
  f.scene.splat = SplatMode::Point;
  f.scene.composite = Composite::Over;
  RenderTimings on, off;
  const Image a = render_scene(f.scene, f.ps, f.surface, Image::Format::RGBA8, &on);
  f.scene.surfel_lod = false;
  const Image b = render_scene(f.scene, f.ps, f.surface, Image::Format::RGBA8, &off);
  EXPECT_EQ(on.lod_points, 0u);
  EXPECT_EQ(a.rgba8, b.rgba8);
}

TEST(SceneLod, SurfelsAreThinnedWithoutHolesAndLookTheSame) {
  Fixture f = preset_a(24, 512);
  RenderTimings on, off;
  const Image thin = render_scene(f.scene, f.ps, f.surface, Image::Format::RGBA8, &on);
  f.scene.surfel_lod = false;
  const Image full = render_scene(f.scene, f.ps, f.surface, Image::Format::RGBA8, &off);
  EXPECT_EQ(off.lod_points, 0u);
  ASSERT_GT(on.lod_points, 0u);
  EXPECT_LT(on.lod_points, f.ps.size() / 2) << "a dense sample at 512² keeps fewer than half its points";
  const metrics::Quality qt = metrics::quality(thin), qf = metrics::quality(full);
  EXPECT_EQ(qt.holes, 0u);
  EXPECT_LE(qt.speckle, std::max(0.6, 1.25 * qf.speckle));
  // The same picture: the mean grey difference over the covered pixels is a few levels at most.
  double diff = 0;
  std::size_t covered = 0;
  for (std::size_t p = 0; p < full.pixels(); ++p) {
    if (full.rgba8[4 * p + 3] == 0) continue;
    ++covered;
    for (int k = 0; k < 3; ++k) diff += std::abs(int(thin.rgba8[4 * p + k]) - int(full.rgba8[4 * p + k])) / 3.0;
  }
  ASSERT_GT(covered, full.pixels() / 10);
  EXPECT_LT(diff / double(covered), 2.0);
}

// The planes of every point, then thinned (thin_surfels), against the thinning as the planes are
// made (prepare_scene with the view): the same points, planes and footprints, bit for bit.
void expect_same_thinned_set(const Fixture& f, bool consume) {
  const View view = scene_view(f.scene, f.ps);
  PreparedScene two_step = prepare_scene(f.scene, f.ps, f.surface, Image::Format::RGBA8);
  ASSERT_EQ(f.scene.splat, SplatMode::Surfel);
  ASSERT_TRUE(f.scene.surfel_lod);
  two_step.points = thin_surfels(two_step.points, lod_cell_side(two_step.points, world_per_pixel(view)));
  RenderTimings t;
  PointSet copy = f.ps;
  const PreparedScene fused =
      prepare_scene(f.scene, consume ? copy : f.ps, f.surface, Image::Format::RGBA8, &t, consume ? &copy : nullptr, &view);
  const SplatPoints &a = two_step.points, &b = fused.points;
  ASSERT_EQ(a.count, b.count);
  EXPECT_EQ(t.lod_points, b.count);
  EXPECT_LT(b.count, f.ps.size());
  const BigArray<float>* pa[16] = {&a.px, &a.py, &a.pz, &a.pw, &a.ax, &a.ay, &a.az, &a.aw, &a.bx,
                                   &a.by, &a.bz, &a.bw, &a.t,  &a.d,  &a.radius, &a.radius_scale};
  const BigArray<float>* pb[16] = {&b.px, &b.py, &b.pz, &b.pw, &b.ax, &b.ay, &b.az, &b.aw, &b.bx,
                                   &b.by, &b.bz, &b.bw, &b.t,  &b.d,  &b.radius, &b.radius_scale};
  for (int k = 0; k < 16; ++k) {
    ASSERT_EQ(pa[k]->size(), pb[k]->size()) << "plane " << k;
    for (std::size_t i = 0; i < pa[k]->size(); ++i) {
      ASSERT_EQ(std::memcmp(pa[k]->data() + i, pb[k]->data() + i, sizeof(float)), 0) << "plane " << k << ", point " << i;
    }
  }
  if (consume) {
    EXPECT_TRUE(copy.empty()) << "the consumed point set is left empty";
  }
}

TEST(SceneLod, ThinningAsThePlanesAreMadeEqualsThinningThePlanes) {
  // A sample, clipped to its domain (surfels) and with the Embree-free boundary distance, and
  // its points consumed or not; then a point file with radii (no clip, the radii merged per cell).
  Fixture f = preset_a(22, 512);
  expect_same_thinned_set(f, false);
  expect_same_thinned_set(f, true);
  Fixture file = preset_a(20, 256);
  file.scene.points = "points.ply";  // a point file's scene: no clip, the box distance
  file.ps.radius.assign(file.ps.size(), 0.0f);
  for (std::size_t i = 0; i < file.ps.size(); ++i) file.ps.radius[i] = 0.001f * float(1 + i % 7);
  expect_same_thinned_set(file, false);
  expect_same_thinned_set(file, true);  // the radii read before the points are consumed
}

}  // namespace
