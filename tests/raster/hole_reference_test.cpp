// metrics::holes_under_surface (tests/support/image_metrics.h): a hole of the metric that a finer
// render shows to be background (a gap of the picture narrower than the closing) is not counted;
// one where the finer render shows the surface is.
#include <gtest/gtest.h>

#include "tests/support/image_metrics.h"

namespace {

using surf4::Image;

// A w×w RGBA8 image covered (alpha 255) everywhere except where `gap(x, y)` (in [0,1)² units).
template <typename Gap>
Image covered_but(int w, Gap gap) {
  Image im = Image::make(w, w, Image::Format::RGBA8);
  for (int y = 0; y < w; ++y)
    for (int x = 0; x < w; ++x) {
      const bool g = gap((x + 0.5) / w, (y + 0.5) / w);
      for (int k = 0; k < 4; ++k) im.rgba8[4 * (static_cast<std::size_t>(y) * w + x) + k] = g ? 0 : 255;
    }
  return im;
}

TEST(HoleReference, ANarrowTrueGapIsAHoleOfTheMetricButNotUnderTheSurface) {
  // A slit 2/64 wide down the middle: at 64² it is 2 px, which the 7×7 closing fills.
  auto slit = [](double x, double y) { return x > 31.0 / 64 && x < 33.0 / 64 && y > 0.2 && y < 0.8; };
  const Image small = covered_but(64, slit);
  const surf4::metrics::Quality q = surf4::metrics::quality(small);
  ASSERT_GT(q.holes, 20u);  // the metric counts the slit
  const Image fine_gap = covered_but(256, slit);
  EXPECT_EQ(surf4::metrics::holes_under_surface(small, fine_gap, 4), 0u);
  // Where the finer render covers the slit, the same pixels are holes under S.
  const Image fine_full = covered_but(256, [](double, double) { return false; });
  EXPECT_EQ(surf4::metrics::holes_under_surface(small, fine_full, 4), q.holes);
  // A finer image of the wrong size counts nothing.
  EXPECT_EQ(surf4::metrics::holes_under_surface(small, fine_full, 2), 0u);
}

}  // namespace
