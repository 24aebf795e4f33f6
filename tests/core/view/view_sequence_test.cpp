// One scale and centre fitted to every frame of an animation (core/view/view_sequence.h).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/geom/point_set.h"
#include "core/view/path.h"
#include "core/view/view_sequence.h"

namespace {

TEST(SequenceFit, EveryFrameFitsAndTheTightestTouchesTheMargin) {
  // Points on a torus-like surface in R4, shifted off the origin.
  surf4::PointSet ps;
  for (int i = 0; i < 400; ++i) {
    const double u = 0.0157 * i * 7, v = 0.0157 * i * 3;
    const float p[12] = {float(1 + std::cos(u)), float(std::sin(u) + 0.5), float(2 * std::cos(v)), float(std::sin(v) - 1)};
    ps.data.insert(ps.data.end(), p, p + 12);
  }
  const std::vector<surf4::EulerAngles> frames = surf4::AnglePath::segment({0, 0, 0, 0, 0, 0}, {0, 90, 0, 45, 0, 0}).frames(9);
  const surf4::SequenceFit fit = surf4::fit_sequence(frames, 200, 100, ps);
  double worst = 0;
  for (const auto& f : frames) {
    const surf4::View v = surf4::sequence_view(f, 200, 100, fit);
    const auto ns = v.ndc_scale();
    for (std::size_t i = 0; i < ps.size(); ++i) {
      const float* q = ps.point(i);
      const auto s = v.project({q[0], q[1], q[2], q[3]});
      worst = std::max({worst, std::abs(s[0] * ns[0]), std::abs(s[1] * ns[1])});
    }
  }
  EXPECT_NEAR(worst, surf4::kFitMargin, 1e-9);
}

}  // namespace
