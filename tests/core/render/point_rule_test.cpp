// GL's point rule as both backends compute it (core/render/point_rule.h): the first pixel a
// point of a given size covers, after the snap to 1/256 pixel. Where whole points land on every
// backend is in the Renderer conformance suite (tests/support/renderer_conformance.h).
#include <gtest/gtest.h>

#include "core/render/point_rule.h"

namespace surf4 {
namespace {

TEST(SplatterPointRule, FirstCoveredPixel) {
  // Size 1: pixel i is covered when i + ½ lies in [xs − ½, xs + ½).
  EXPECT_EQ(first_covered_pixel(3.0f, 1), 2);    // exact integer: the centre 2.5 is in [2.5, 3.5)
  EXPECT_EQ(first_covered_pixel(3.5f, 1), 3);    // half-way: centre 3.5 in [3, 4)
  EXPECT_EQ(first_covered_pixel(3.25f, 1), 3);
  EXPECT_EQ(first_covered_pixel(2.999f, 1), 2);  // below the integer
  // Snapping to 1/256: 3 + 0.5/256 is a tie that rounds to even (768), 3 + 0.7/256 rounds up.
  EXPECT_EQ(first_covered_pixel(3.0f + 0.5f / 256.0f, 1), 2);
  EXPECT_EQ(first_covered_pixel(3.0f + 0.7f / 256.0f, 1), 3);
  EXPECT_EQ(first_covered_pixel(3.0f - 0.3f / 256.0f, 1), 2);  // snaps up to exactly 3
  // Size 2 at 3.0 covers centres 2.5, 3.5; size 3 at 3.5 covers 2.5, 3.5, 4.5.
  EXPECT_EQ(first_covered_pixel(3.0f, 2), 2);
  EXPECT_EQ(first_covered_pixel(3.5f, 2), 2);
  EXPECT_EQ(first_covered_pixel(3.5f, 3), 2);
  EXPECT_EQ(first_covered_pixel(3.0f, 3), 1);  // [1.5, 4.5): centres 1.5, 2.5, 3.5
  EXPECT_EQ(first_covered_pixel(0.0f, 1), -1);
}

}  // namespace
}  // namespace surf4
