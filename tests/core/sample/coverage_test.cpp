// The coverage figures of `surf4 profile` (core/sample/coverage.h): distance statistics, the
// closing of a footprint mask and the hole fraction.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "core/sample/coverage.h"
#include "core/sample/nearest_grid.h"

namespace {

TEST(Coverage, StatisticsOfTheNearestDistances) {
  // Sample: the origin. Reference: 100 points at distances 0.01, 0.02, ..., 1.00 along x.
  const std::vector<float> sample = {0, 0, 0, 0};
  std::vector<float> ref;
  for (int i = 1; i <= 100; ++i) ref.insert(ref.end(), {0.01f * i, 0, 0, 0});
  const surf4::CoverageStats s = surf4::coverage(surf4::NearestGrid(sample.data(), 1, 4), ref);
  EXPECT_EQ(s.queries, 100u);
  EXPECT_FLOAT_EQ(static_cast<float>(s.max), 1.0f);
  EXPECT_FLOAT_EQ(static_cast<float>(s.p99), 0.99f);
  EXPECT_NEAR(s.mean, 0.505, 1e-6);
}

TEST(Coverage, ClosingFillsPinholesAndHoleFractionCountsTheRest) {
  const int w = 8, h = 6;
  std::vector<uint8_t> m(w * h, 0);
  for (int y = 1; y < 5; ++y)
    for (int x = 1; x < 7; ++x) m[y * w + x] = 1;
  m[2 * w + 3] = 0;  // a pinhole
  const std::vector<uint8_t> closed = surf4::close_mask(m, w, h, 1);
  EXPECT_EQ(closed[2 * w + 3], 1) << "the pinhole is filled";
  for (int i = 0; i < w * h; ++i) {
    if (i == 2 * w + 3) continue;
    EXPECT_EQ(closed[i], m[i]) << "pixel " << i << " moved";
  }
  EXPECT_DOUBLE_EQ(surf4::hole_fraction(closed, m), 1.0 / 24);
  EXPECT_DOUBLE_EQ(surf4::hole_fraction(closed, closed), 0.0);
  EXPECT_DOUBLE_EQ(surf4::hole_fraction(std::vector<uint8_t>(4, 0), std::vector<uint8_t>(4, 0)), 0.0);
  // A footprint touching the image border keeps its border pixels.
  const std::vector<uint8_t> full(w * h, 1);
  EXPECT_EQ(surf4::close_mask(full, w, h, 2), full);
}

}  // namespace
