// prepare_scene (pipeline/scene_render.h) gives surfels the sampled piece S ∩ Ω only: the points
// that refinement moved beyond the domain are left out, and point splats keep every point.
#include <gtest/gtest.h>

#include "core/expr/compile.h"
#include "core/expr/presets.h"
#include "core/sample/sampler.h"
#include "pipeline/scene_render.h"

namespace {

using namespace surf4;

TEST(SceneClip, SurfelsKeepThePointsInsideTheDomainAndPointSplatsKeepAll) {
  const Box omega = Box::cube(4, -2, 2);
  SampleOptions o;
  o.depth = 16;
  const PointSet ps = sample(compile_map(find_preset("b")->map), omega, o);
  std::size_t inside = 0;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    bool in = true;
    for (int k = 0; k < 4; ++k) in = in && ps.point(i)[k] >= -2.0f && ps.point(i)[k] <= 2.0f;
    inside += in;
  }
  ASSERT_LT(inside, ps.size());  // refinement left some points outside Ω
  ASSERT_GT(inside, ps.size() / 2);
  SceneSurface surface;
  surface.map = [] { return compile_map(find_preset("b")->map); };
  surface.domain = [&] { return omega; };
  Scene s;
  s.boundary_distance = BoundaryMode::Box;
  s.splat = SplatMode::Surfel;
  const PreparedScene surfels = prepare_scene(s, ps, surface, Image::Format::RGBA8);
  EXPECT_EQ(surfels.points.count, inside);
  for (std::size_t j = 0; j < surfels.points.count; ++j) {
    const float p[4] = {surfels.points.px[j], surfels.points.py[j], surfels.points.pz[j], surfels.points.pw[j]};
    for (float v : p) ASSERT_TRUE(v >= -2.0f && v <= 2.0f) << j;
  }
  s.splat = SplatMode::Point;
  EXPECT_EQ(prepare_scene(s, ps, surface, Image::Format::RGBA8).points.count, ps.size());
}

}  // namespace
