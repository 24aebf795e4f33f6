// The nearest-point grid behind the coverage figures (core/sample/nearest_grid.h), against brute force.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "core/sample/nearest_grid.h"

namespace {

double brute(const std::vector<float>& pts, const float* q) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < pts.size(); i += 4) {
    double s = 0;
    for (int a = 0; a < 4; ++a) s += (double(q[a]) - pts[i + a]) * (double(q[a]) - pts[i + a]);
    best = std::min(best, s);
  }
  return std::sqrt(best);
}

TEST(NearestGrid, MatchesBruteForceNearAndFar) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0, 2 * M_PI), n(-1, 1);
  // A torus patch in R4 with a gap, and a small far cluster.
  std::vector<float> pts;
  for (int i = 0; i < 3000; ++i) {
    const double s = u(rng), t = 0.8 * u(rng);
    for (double v : {std::cos(s), std::sin(s), 0.7 * std::cos(t), 0.7 * std::sin(t)}) pts.push_back(static_cast<float>(v));
  }
  for (int i = 0; i < 20; ++i)
    for (int a = 0; a < 4; ++a) pts.push_back(static_cast<float>(5 + 0.01 * n(rng)));
  const surf4::NearestGrid grid(pts.data(), pts.size() / 4, 4);
  EXPECT_EQ(grid.size(), 3020u);
  std::vector<float> queries;
  for (int i = 0; i < 2000; ++i) {
    const double s = u(rng), t = u(rng), e = i % 10 == 0 ? 3 * n(rng) : 0.05 * n(rng);  // near S, in the gap, far off
    for (double v : {std::cos(s) + e, std::sin(s) - e, 0.7 * std::cos(t), 0.7 * std::sin(t) + e}) queries.push_back(static_cast<float>(v));
  }
  for (float v : {40.0f, -3.0f, 2.5f, 9.0f}) queries.push_back(v);  // outside the grid's key range
  const std::vector<float> d = grid.nearest_distances(queries.data(), queries.size() / 4, 4);
  ASSERT_EQ(d.size(), queries.size() / 4);
  for (std::size_t i = 0; i < d.size(); ++i) {
    const double b = brute(pts, &queries[4 * i]);
    ASSERT_EQ(d[i], static_cast<float>(b)) << "query " << i;
    const double one = grid.nearest({queries[4 * i], queries[4 * i + 1], queries[4 * i + 2], queries[4 * i + 3]});
    ASSERT_EQ(one, b) << "query " << i;
  }
  const surf4::NearestGrid empty(pts.data(), 0, 4);
  EXPECT_TRUE(std::isinf(empty.nearest({0, 0, 0, 0})));
}

}  // namespace
