// The splat planes (core/render/splat_points.h): a point set's planes keep every point in its
// order, or, with a clip box, exactly the points inside it, each with its own transfer value,
// boundary distance and radius.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "core/render/splat_points.h"

namespace {

using surf4::Box;
using surf4::PointSet;

// Points along the x axis at the given x, tangents along x and y.
PointSet line(const std::vector<float>& xs) {
  PointSet ps;
  for (float x : xs) {
    const float p[12] = {x, 0.5f, -0.25f, 0, 1, 0, 0, 0, 0, 1, 0, 0};
    ps.data.insert(ps.data.end(), p, p + 12);
  }
  return ps;
}

TEST(SplatPoints, KeepsEveryPointInOrderWithoutAClipBox) {
  const PointSet ps = line({-3, -2, 0, 2, 3});
  const std::vector<float> t = {10, 11, 12, 13, 14};
  const surf4::SplatPoints s = surf4::make_splat_points(ps, t, {});
  ASSERT_EQ(s.count, 5u);
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(s.px[i], ps.point(i)[0]);
    EXPECT_EQ(s.t[i], t[i]);
    EXPECT_EQ(s.d[i], std::numeric_limits<float>::infinity());
  }
}

TEST(SplatPoints, AClipBoxKeepsExactlyThePointsInsideInOrder) {
  // Many points, so the parallel blocks (16384 points each) each keep their own share.
  std::vector<float> xs;
  for (int i = 0; i < 70000; ++i) xs.push_back(-2.5f + 5.0f * static_cast<float>(i % 997) / 996.0f);
  xs.push_back(std::numeric_limits<float>::quiet_NaN());
  xs.push_back(2.0f);   // on the boundary: kept
  xs.push_back(-2.0f);  // on the boundary: kept
  PointSet ps = line(xs);
  std::vector<float> t(xs.size()), d(xs.size());
  ps.radius.resize(xs.size());
  for (std::size_t i = 0; i < xs.size(); ++i)
    t[i] = static_cast<float>(i), d[i] = static_cast<float>(2 * i), ps.radius[i] = static_cast<float>(3 * i);
  const Box omega = Box::cube(4, -2, 2);
  const surf4::SplatPoints s = surf4::make_splat_points(ps, t, d, &omega);
  std::vector<std::size_t> inside;
  for (std::size_t i = 0; i < xs.size(); ++i)
    if (xs[i] >= -2.0f && xs[i] <= 2.0f) inside.push_back(i);
  ASSERT_EQ(s.count, inside.size());
  ASSERT_LT(inside.size(), xs.size() - 10000);  // the clip removed points
  for (std::size_t j = 0; j < inside.size(); ++j) {
    const std::size_t i = inside[j];
    ASSERT_EQ(s.px[j], xs[i]) << j;
    ASSERT_EQ(s.t[j], t[i]) << j;
    ASSERT_EQ(s.d[j], d[i]) << j;
    ASSERT_EQ(s.radius[j], ps.radius[i]) << j;
    ASSERT_EQ(s.ax[j], 1.0f);
    ASSERT_EQ(s.by[j], 1.0f);
  }
}

TEST(SplatPoints, AClipBoxChecksEveryAxis) {
  PointSet ps;
  const float p[3][12] = {{0, 0, 0, 2.5f, 1, 0, 0, 0, 0, 1, 0, 0},
                          {0, 0, -2.5f, 0, 1, 0, 0, 0, 0, 1, 0, 0},
                          {1, 1, 1, 1, 1, 0, 0, 0, 0, 1, 0, 0}};
  for (const auto& q : p) ps.data.insert(ps.data.end(), q, q + 12);
  const Box omega = Box::cube(4, -2, 2);
  const surf4::SplatPoints s = surf4::make_splat_points(ps, {}, {}, &omega);
  ASSERT_EQ(s.count, 1u);
  EXPECT_EQ(s.pw[0], 1.0f);
  const Box three = Box::cube(3, -2, 2);
  EXPECT_THROW(surf4::make_splat_points(ps, {}, {}, &three), std::invalid_argument);
}

TEST(SplatPoints, ConsumingThePointsGivesTheSamePlanesAndLeavesThemEmpty) {
  // Several slabs of blocks (8 blocks of 16384 points each), so that pages are released while
  // later slabs are still to be read; clipped and not.
  std::vector<float> xs;
  for (std::size_t i = 0; i < 300000; ++i) xs.push_back(-2.5f + 5.0f * static_cast<float>((i * 7919) % 10007) / 10006.0f);
  const Box omega = Box::cube(4, -2, 2);
  for (const Box* clip : {static_cast<const Box*>(nullptr), &omega}) {
    const PointSet ps = line(xs);
    std::vector<float> t(xs.size());
    for (std::size_t i = 0; i < xs.size(); ++i) t[i] = static_cast<float>(i);
    const surf4::SplatPoints kept = surf4::make_splat_points(ps, t, {}, clip);
    PointSet owned = line(xs);
    const surf4::SplatPoints consumed = surf4::make_splat_points(owned, t, {}, clip, &owned);
    EXPECT_TRUE(owned.empty());
    ASSERT_EQ(consumed.count, kept.count);
    for (std::size_t j = 0; j < kept.count; ++j) {
      ASSERT_EQ(consumed.px[j], kept.px[j]) << j;
      ASSERT_EQ(consumed.t[j], kept.t[j]) << j;
      ASSERT_EQ(consumed.ax[j], kept.ax[j]) << j;
    }
  }
  PointSet a = line({0}), b = line({0});
  EXPECT_THROW(surf4::make_splat_points(a, {}, {}, nullptr, &b), std::invalid_argument);
}

TEST(SplatPoints, ChosenPointsAndPositionsAloneAreThoseOfTheWholePlanes) {
  // Points chosen by index (every third, over several slabs), consumed or not, against the planes
  // of every point; the positions alone of the clipped points, with where each came from.
  std::vector<float> xs;
  for (std::size_t i = 0; i < 300000; ++i) xs.push_back(-2.5f + 5.0f * static_cast<float>((i * 7919) % 10007) / 10006.0f);
  const PointSet ps = line(xs);
  std::vector<float> t(xs.size());
  for (std::size_t i = 0; i < xs.size(); ++i) t[i] = static_cast<float>(i);
  const surf4::SplatPoints all = surf4::make_splat_points(ps, t, {});
  std::vector<uint32_t> only;
  for (uint32_t i = 1; i < xs.size(); i += 3) only.push_back(i);
  for (const bool consume : {false, true}) {
    PointSet owned = line(xs);
    const surf4::SplatPoints some = surf4::make_splat_points(owned, t, {}, only, consume ? &owned : nullptr);
    EXPECT_EQ(owned.empty(), consume);
    ASSERT_EQ(some.count, only.size());
    for (std::size_t j = 0; j < only.size(); ++j) {
      ASSERT_EQ(some.px[j], all.px[only[j]]) << j;
      ASSERT_EQ(some.ax[j], all.ax[only[j]]) << j;
      ASSERT_EQ(some.t[j], all.t[only[j]]) << j;
      ASSERT_EQ(some.d[j], all.d[only[j]]) << j;
    }
  }
  const std::vector<uint32_t> unordered = {5, 3}, beyond = {static_cast<uint32_t>(xs.size())};
  EXPECT_THROW(surf4::make_splat_points(ps, t, {}, unordered), std::invalid_argument);
  EXPECT_THROW(surf4::make_splat_points(ps, t, {}, beyond), std::invalid_argument);

  const Box omega = Box::cube(4, -2, 2);
  const surf4::SplatPoints clipped = surf4::make_splat_points(ps, t, {}, &omega);
  surf4::BulkVector<uint32_t> source;
  const surf4::SplatPoints pos = surf4::make_position_planes(ps, &omega, &source);
  ASSERT_EQ(pos.count, clipped.count);
  ASSERT_EQ(source.size(), pos.count);
  EXPECT_LT(pos.count, xs.size()) << "some points lie beyond the domain";
  EXPECT_TRUE(pos.ax.empty() && pos.t.empty()) << "positions alone";
  for (std::size_t j = 0; j < pos.count; ++j) {
    ASSERT_EQ(pos.px[j], clipped.px[j]) << j;
    ASSERT_EQ(pos.px[j], ps.point(source[j])[0]) << j;
    ASSERT_EQ(clipped.t[j], t[source[j]]) << j;
  }
}

}  // namespace
