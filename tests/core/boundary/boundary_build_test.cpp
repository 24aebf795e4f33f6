// Tests of BoundaryDistance::build, the whole stage from F: D against closed forms for the cut
// cylinder, preset a (also on its sampled points) and n = 3; no boundary for the Clifford torus.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "core/boundary/boundary_distance.h"
#include "core/expr/compile.h"
#include "core/expr/presets.h"
#include "core/sample/sampler.h"
#include "tests/core/boundary/boundary_test_support.h"

namespace surf4 {
namespace {

using namespace surf4::testing;
constexpr double kInf = std::numeric_limits<double>::infinity();
const Box kDomain = Box::cube(4, -2, 2);

TEST(BoundaryBuild, CutCylinder) {
  BoundaryStats st;
  const auto bd = BoundaryDistance::build(compile_map("x^2 + y^2 - 1, z - 0.3*w"), kDomain, {}, &st);
  // Only the facets w = ±2 meet the cylinder (x, y stay in the unit circle, z = 0.3 w in
  // [-0.6, 0.6]).
  EXPECT_EQ(st.facets_with_boundary, 2);
  EXPECT_GT(st.samples, 100u);
  EXPECT_LE(st.samples, st.raw_samples);
  EXPECT_GT(st.facet_depth, 0);
  EXPECT_LE(st.spacing, kDomain.diagonal() / 128);
  const PointSet ps = cylinder_points(20000, 2);
  std::vector<float> d(ps.size()), d1(ps.size());
  bd.distances(ps, kInf, d.data());
  bd.distances(ps, 1.0, d1.data());
  double max_err = 0;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    const double exact = cylinder_distance(ps.point(i)[3]);
    max_err = std::max(max_err, std::fabs(d[i] - exact));
    ASSERT_NEAR(d1[i], std::min(exact, 1.0), 2e-4);
  }
  EXPECT_LT(max_err, 2e-4) << max_err;
}

TEST(BoundaryBuild, PresetAAgainstItsClosedFormBoundary) {
  BoundaryStats st;
  const auto bd = BoundaryDistance::build(compile_map(find_preset("a")->map), kDomain, {}, &st);
  EXPECT_EQ(st.facets_with_boundary, 4);  // x = ±2 and y = ±2
  const auto ref = graph_a_boundary_dense(2e-4);
  const PointSet ps = graph_a_points(500, 3);
  std::vector<float> d(ps.size());
  bd.distances(ps, kInf, d.data());
  double max_err = 0;
  for (std::size_t i = 0; i < ps.size(); ++i) max_err = std::max(max_err, std::fabs(d[i] - brute_distance(ps.point(i), ref)));
  // Segments of half-length 1.5 h (h ~ 0.054) on curves of curvature O(1): ~1e-4; the
  // reference is within 1e-4. Bare points at this spacing would be off by ~1e-2.
  EXPECT_LT(max_err, 5e-4) << max_err;
  // A finer spacing is more accurate.
  BoundaryOptions fine;
  fine.spacing = 1.0 / 64;
  const auto bdf = BoundaryDistance::build(compile_map(find_preset("a")->map), kDomain, fine);
  EXPECT_GT(bdf.sample_count(), 2 * bd.sample_count());
  bdf.distances(ps, kInf, d.data());
  double max_err_fine = 0;
  for (std::size_t i = 0; i < ps.size(); ++i)
    max_err_fine = std::max(max_err_fine, std::fabs(d[i] - brute_distance(ps.point(i), ref)));
  EXPECT_LT(max_err_fine, max_err);
}

TEST(BoundaryBuild, SampledPresetAPoints) {
  // The real pipeline: sampler points of preset a (coherent leaf order), distances from the
  // built boundary, against brute force over the closed-form boundary.
  const Tape F = compile_map(find_preset("a")->map);
  SampleOptions so;
  so.depth = 20;
  so.refine = 1;
  const PointSet ps = sample(F, kDomain, so);
  ASSERT_GT(ps.size(), 1000u);
  const auto bd = BoundaryDistance::build(F, kDomain);
  std::vector<float> d(ps.size());
  bd.distances(ps, 0.5, d.data());
  const auto ref = graph_a_boundary_dense(2e-4);
  int below = 0;
  for (std::size_t i = 0; i < ps.size(); i += 97) {
    const double exact = std::min(brute_distance(ps.point(i), ref), 0.5);
    ASSERT_NEAR(d[i], exact, 5e-4) << "point " << i;
    below += exact < 0.5;
  }
  EXPECT_GT(below, 20);
}

TEST(BoundaryBuild, CliffordTorusHasNoBoundary) {
  BoundaryStats st;
  const auto bd = BoundaryDistance::build(compile_map(find_preset("d")->map), kDomain, {}, &st);
  EXPECT_FALSE(bd.has_boundary());
  EXPECT_EQ(st.facets_with_boundary, 0);
  EXPECT_EQ(st.raw_samples, 0u);
  SampleOptions so;
  so.depth = 16;
  so.refine = 0;
  const PointSet ps = sample(compile_map(find_preset("d")->map), kDomain, so);
  ASSERT_FALSE(ps.empty());
  std::vector<float> d(ps.size());
  bd.distances(ps, kInf, d.data());
  for (float v : d) ASSERT_EQ(v, std::numeric_limits<float>::infinity());
  bd.distances(ps, 1.0, d.data());
  for (float v : d) ASSERT_EQ(v, 1.0f);  // fb = min(1, kb·D) = 1
}

TEST(BoundaryBuild, ThreeDimensionalSurface) {
  // The unit-radius cylinder x² + y² = 1 in [-2,2]^3: boundary circles on z = ±2.
  const Box dom = Box::cube(3, -2, 2);
  BoundaryStats st;
  const auto bd = BoundaryDistance::build(compile_map("x^2 + y^2 - 1", 3), dom, {}, &st);
  EXPECT_EQ(st.facets_with_boundary, 2);
  PointSet ps;
  ps.dim = 3;
  ps.tangent_dim = 0;
  for (int i = 0; i < 500; ++i) {
    const double t = 0.1 * i, z = -2 + 4.0 * i / 500;
    ps.data.insert(ps.data.end(), {float(std::cos(t)), float(std::sin(t)), float(z)});
  }
  std::vector<float> d(ps.size());
  bd.distances(ps, kInf, d.data());
  for (std::size_t i = 0; i < ps.size(); ++i) ASSERT_NEAR(d[i], 2 - std::fabs(ps.point(i)[2]), 2e-4);
}

TEST(BoundaryBuild, RejectsWhatItCannotDo) {
  EXPECT_THROW(BoundaryDistance::build(compile_map("x - y"), kDomain), std::invalid_argument);  // a 3-fold
  EXPECT_THROW(BoundaryDistance::build(compile_map("x, y, z"), kDomain), std::invalid_argument);
  EXPECT_THROW(BoundaryDistance::build(compile_map("x, y"), Box::cube(3, -1, 1)), std::invalid_argument);
  EXPECT_THROW(BoundaryDistance::build(compile_map("x1, x2, x3", 5), Box::cube(5, -1, 1)), std::invalid_argument);
  Box bad = kDomain;
  bad.lo[2] = 3;
  EXPECT_THROW(BoundaryDistance::build(compile_map("x, y"), bad), SampleError);
}

}  // namespace
}  // namespace surf4
