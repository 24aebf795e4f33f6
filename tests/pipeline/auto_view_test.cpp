// The automatic view (pipeline/auto_view.h): a plane seen edge-on at angles 0 is turned
// face-on, a plane seen face-on keeps angles 0, and the measure counts covered cells.
#include <gtest/gtest.h>

#include <cmath>

#include "core/view/view.h"
#include "pipeline/auto_view.h"

namespace {

using surf4::PointSet;

// A grid of n×n points on the plane spanned by axes a and b, side 4, tangents along them.
PointSet plane(int a, int b, int n) {
  PointSet ps;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      float p[12] = {};
      p[a] = -2.0f + 4.0f * (static_cast<float>(i) + 0.5f) / static_cast<float>(n);
      p[b] = -2.0f + 4.0f * (static_cast<float>(j) + 0.5f) / static_cast<float>(n);
      p[4 + a] = 1, p[8 + b] = 1;
      ps.data.insert(ps.data.end(), p, p + 12);
    }
  return ps;
}

// |det| of the screen rows m1, m2 restricted to the axes a, b: 1 when the plane of a and b
// is seen face-on, 0 edge-on.
double face_on(const std::array<double, 6>& angles, int a, int b) {
  const surf4::Mat4d r = surf4::view_rotation(angles);
  return std::abs(r[0][a] * r[1][b] - r[0][b] * r[1][a]);
}

TEST(AutoView, TurnsAPlaneSeenEdgeOnFaceOn) {
  const PointSet ps = plane(1, 3, 100);  // the y-w plane: a segment at angles 0
  ASSERT_LT(face_on({}, 1, 3), 1e-12);
  const surf4::AutoView v = surf4::choose_auto_view(ps);
  EXPECT_GT(face_on(v.angles, 1, 3), 0.9) << v.angles[0] << "," << v.angles[1] << "," << v.angles[2] << ","
                                           << v.angles[3] << "," << v.angles[4] << "," << v.angles[5];
  EXPECT_LT(v.area_at_zero, 0.1);
  EXPECT_GT(v.area, 0.8);
  EXPECT_GT(v.views, 48);
  EXPECT_LT(v.views, 2000);
}

TEST(AutoView, KeepsAnglesZeroForAPlaneSeenFaceOn) {
  const surf4::AutoView v = surf4::choose_auto_view(plane(0, 1, 100));
  for (double a : v.angles) EXPECT_EQ(a, 0);
  EXPECT_GT(v.area, 0.9);
  EXPECT_EQ(v.area, v.area_at_zero);
}

TEST(AutoView, IsDeterministicAndSafeOnEmptyInput) {
  const PointSet ps = plane(2, 3, 60);
  EXPECT_EQ(surf4::choose_auto_view(ps).angles, surf4::choose_auto_view(ps).angles);
  const surf4::AutoView none = surf4::choose_auto_view(PointSet{});
  for (double a : none.angles) EXPECT_EQ(a, 0);
  EXPECT_EQ(none.area, 0);
}

TEST(AutoView, ProjectedAreaCountsCoveredCells) {
  const PointSet one = plane(0, 1, 1);
  EXPECT_EQ(surf4::projected_area(one, {}, 1, 4), 0.0);  // one point: no extent
  const PointSet grid = plane(0, 1, 8);
  EXPECT_DOUBLE_EQ(surf4::projected_area(grid, {}, 1, 4), 1.0);
  EXPECT_NEAR(surf4::projected_area(grid, {0, 90, 0, 0, 0, 0}, 1, 4), 0.0, 1e-12);  // y -> z: edge-on
  // Without frames: the covered share alone (an 8x8 grid seen edge-on is a segment, one row of 4).
  PointSet bare = grid;
  bare.tangent_dim = 0;
  bare.data.clear();
  for (std::size_t i = 0; i < grid.size(); ++i) bare.data.insert(bare.data.end(), grid.point(i), grid.point(i) + 4);
  EXPECT_DOUBLE_EQ(surf4::projected_area(bare, {}, 1, 4), 1.0);
  EXPECT_DOUBLE_EQ(surf4::projected_area(bare, {0, 90, 0, 0, 0, 0}, 1, 4), 4.0 / 16.0);
}

}  // namespace
