// Animation paths (core/view/path.h): the straight segment and Catmull-Rom keyframe curves,
// open and closed.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/view/path.h"

namespace {

TEST(AnglePath, SegmentIsTheStraightLineWithExactEnds) {
  const surf4::EulerAngles a{10, 20, 30, 40, 50, 60}, b{-10, 0, 90, 40, 5, 0};
  const surf4::AnglePath p = surf4::AnglePath::segment(a, b);
  const std::vector<surf4::EulerAngles> f = p.frames(5);
  ASSERT_EQ(f.size(), 5u);
  EXPECT_EQ(f.front(), a);
  EXPECT_EQ(f.back(), b);
  for (int i = 0; i < 6; ++i) EXPECT_DOUBLE_EQ(f[1][i], 0.75 * a[i] + 0.25 * b[i]);
  EXPECT_EQ(p.frames(1).front(), a);
}

TEST(AnglePath, CatmullRomPassesThroughKeyframesAndEasesAtOpenEnds) {
  const std::vector<surf4::EulerAngles> keys = {{0, 0, 0, 0, 0, 0}, {30, 60, 0, 10, 0, 0}, {90, 0, 45, 10, 20, 0}, {0, 30, 0, 0, 0, 90}};
  const surf4::AnglePath p = surf4::AnglePath::catmull_rom(keys);
  EXPECT_FALSE(p.closed());
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 6; ++i) EXPECT_NEAR(p.at(j / 3.0)[i], keys[j][i], 1e-12) << j;
  // At rest at the ends: the change over a small step is second order, about
  // (3h)^2 (3 |key difference| + |tangent|) <= 3e-5 here, where a nonzero end slope s would
  // move it by 3h |s| (3e-3 for s = 10).
  const double h = 1e-4;
  for (int i = 0; i < 6; ++i) {
    EXPECT_LT(std::abs(p.at(h)[i] - keys[0][i]), 1e-3);
    EXPECT_LT(std::abs(p.at(1 - h)[i] - keys[3][i]), 1e-3);
  }
  // Smooth through an inner keyframe: equal one-sided slopes. One-sided differences are off
  // by about h |f''| / 2 and f'' jumps at a keyframe, so the step must be small.
  const double hs = 1e-7;
  for (int i = 0; i < 6; ++i) {
    const double left = (p.at(1 / 3.0)[i] - p.at(1 / 3.0 - hs)[i]) / hs, right = (p.at(1 / 3.0 + hs)[i] - p.at(1 / 3.0)[i]) / hs;
    EXPECT_NEAR(left, right, 1e-2 * (1 + std::abs(left)));
  }
}

TEST(AnglePath, ClosedPathHasEqualSlopesWhereItWraps) {
  const std::vector<surf4::EulerAngles> keys = {{0, 0, 0, 0, 0, 0}, {90, 30, 0, 0, 0, 0}, {0, 60, 90, 0, 0, 0}, {0, 0, 0, 0, 0, 0}};
  const surf4::AnglePath p = surf4::AnglePath::catmull_rom(keys);
  EXPECT_TRUE(p.closed());
  const double h = 1e-5;
  for (int i = 0; i < 3; ++i) {
    const double start = (p.at(h)[i] - p.at(0)[i]) / h, end = (p.at(1)[i] - p.at(1 - h)[i]) / h;
    EXPECT_NEAR(start, end, 1e-2 * (1 + std::abs(start))) << i;
  }
  EXPECT_NE((p.at(h)[0] - p.at(0)[0]) / h, 0.0);  // not at rest
}

}  // namespace
