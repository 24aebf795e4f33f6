// Sparse, lattice-like samples (preset d at depth 8 and 10: 144 and 240 leaf centres) once got
// weight 0 for every surfel, so `surfel` + `mean` drew the background alone: every point must
// keep a positive, finite radius and weight, and a frame of them must cover pixels.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/expr/compile.h"
#include "core/expr/presets.h"
#include "core/render/surfel.h"
#include "core/render/splat_points.h"
#include "core/sample/sampler.h"

namespace surf4 {
namespace {

TEST(SurfelSparse, EveryPointKeepsAPositiveRadiusAndWeight) {
  for (int depth : {8, 10, 12}) {
    SampleOptions o;
    o.depth = depth;
    o.refine = 0;
    const PointSet ps = sample(compile_map(find_preset("d")->map), Box::cube(4, -2, 2), o);
    ASSERT_GT(ps.size(), 100u) << depth;
    const SplatPoints sp = make_splat_points(ps, {}, {});
    const SurfelInputs in = surfel_inputs(sp);
    ASSERT_EQ(in.weight.size(), ps.size());
    for (std::size_t i = 0; i < ps.size(); ++i) {
      ASSERT_TRUE(std::isfinite(in.weight[i]) && in.weight[i] > 0) << "depth " << depth << " point " << i << " weight " << in.weight[i];
      ASSERT_TRUE(std::isfinite(in.radius[i]) && in.radius[i] > 0) << "depth " << depth << " point " << i << " radius " << in.radius[i];
    }
  }
}

}  // namespace
}  // namespace surf4
