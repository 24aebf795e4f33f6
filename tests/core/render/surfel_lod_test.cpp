// The surfels' level of detail (core/render/surfel_lod.h, docs/DESIGN.md §5 "Level of detail"):
// one point per occupied cell, the one nearest the cell's centre, against a brute-force map of
// the cells; the same kept set in any point order and for any thread count; every component of
// a two-component sample kept; a point file's radii merged over each cell; the cell side
// following the points' density and the pixel size.
#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <map>
#include <numeric>
#include <random>
#include <set>
#include <vector>

#include "bench/bench_points.h"
#include "core/render/splat_points.h"
#include "core/render/surfel_lod.h"

namespace surf4 {
namespace {

using Cell = std::array<int64_t, 4>;

Cell cell_of(const SplatPoints& s, std::size_t i, double side) {
  const float* pl[4] = {s.px.data(), s.py.data(), s.pz.data(), s.pw.data()};
  Cell c;
  for (int k = 0; k < 4; ++k) c[k] = static_cast<int64_t>(std::floor(double(pl[k][i]) / side));
  return c;
}

double centre_distance2(const SplatPoints& s, std::size_t i, double side) {
  const float* pl[4] = {s.px.data(), s.py.data(), s.pz.data(), s.pw.data()};
  double d2 = 0;
  for (int k = 0; k < 4; ++k) {
    const double u = double(pl[k][i]) / side;
    const double d = u - std::floor(u) - 0.5;
    d2 += d * d;
  }
  return static_cast<float>(d2);  // compared as the selection compares: rounded to float
}

std::array<float, 4> position(const SplatPoints& s, std::size_t i) { return {s.px[i], s.py[i], s.pz[i], s.pw[i]}; }

// A torus of the default sample's density: 200 000 points on the Clifford torus.
SplatPoints torus(std::size_t n = 200000, uint64_t seed = 7) {
  return make_splat_points(bench::clifford_torus(n, seed), {}, {});
}

TEST(SurfelLod, KeepsOnePointPerOccupiedCellTheOneNearestItsCentre) {
  const SplatPoints s = torus();
  const double side = 0.02;
  std::map<Cell, std::vector<std::size_t>> cells;
  for (std::size_t i = 0; i < s.count; ++i) cells[cell_of(s, i, side)].push_back(i);
  const std::vector<uint32_t> kept = lod_select(s, side);
  ASSERT_EQ(kept.size(), cells.size());
  EXPECT_TRUE(std::is_sorted(kept.begin(), kept.end()));
  EXPECT_LT(kept.size(), s.count / 2) << "the test's cells should hold several points";
  std::set<Cell> seen;
  for (uint32_t i : kept) {
    const Cell c = cell_of(s, i, side);
    EXPECT_TRUE(seen.insert(c).second) << "two kept points in one cell";
    double best = 1e9;
    for (std::size_t j : cells[c]) best = std::min(best, centre_distance2(s, j, side));
    EXPECT_EQ(centre_distance2(s, i, side), best) << "point " << i << " is not its cell's nearest to the centre";
  }
}

TEST(SurfelLod, TheKeptSetDoesNotDependOnThePointOrderNorTheThreads) {
  PointSet ps = bench::clifford_torus(120000, 3);
  const SplatPoints s = make_splat_points(ps, {}, {});
  const double side = 0.03;
  const std::vector<uint32_t> kept = lod_select(s, side);
  // Shuffled: the same points are kept.
  std::vector<std::size_t> perm(ps.size());
  std::iota(perm.begin(), perm.end(), 0);
  std::shuffle(perm.begin(), perm.end(), std::mt19937_64(11));
  PointSet shuffled = ps;
  for (std::size_t i = 0; i < perm.size(); ++i) std::memcpy(shuffled.point(i), ps.point(perm[i]), 12 * sizeof(float));
  const SplatPoints t = make_splat_points(shuffled, {}, {});
  const std::vector<uint32_t> kept_t = lod_select(t, side);
  std::set<std::array<float, 4>> a, b;
  for (uint32_t i : kept) a.insert(position(s, i));
  for (uint32_t i : kept_t) b.insert(position(t, i));
  EXPECT_EQ(a, b);
  EXPECT_EQ(lod_cell_side(s, 0.01), lod_cell_side(t, 0.01));
  // One thread: the same indices, the same side.
  tbb::task_arena one(1);
  std::vector<uint32_t> kept_1;
  double side_1 = 0;
  one.execute([&] { kept_1 = lod_select(s, side), side_1 = lod_cell_side(s, 0.01); });
  EXPECT_EQ(kept_1, kept);
  EXPECT_EQ(side_1, lod_cell_side(s, 0.01));
}

TEST(SurfelLod, KeepsEveryComponentOfATwoComponentSample) {
  // A dense torus and, far from it, a tiny one of 40 points: smaller than one cell.
  PointSet ps = bench::clifford_torus(100000, 5);
  const PointSet tiny = bench::clifford_torus(40, 6);
  const std::size_t big = ps.size();
  ps.data.resize(ps.data.size() + tiny.data.size());
  for (std::size_t i = 0; i < tiny.size(); ++i) {
    float p[12];
    std::memcpy(p, tiny.point(i), sizeof p);
    for (int k = 0; k < 4; ++k) p[k] = 0.001f * p[k] + 3.025f;  // a cell's centre (60.5 cells of 0.05)
    std::memcpy(ps.point(big + i), p, sizeof p);
  }
  const SplatPoints s = make_splat_points(ps, {}, {});
  const SplatPoints thin = thin_surfels(s, 0.05);
  ASSERT_LT(thin.count, s.count / 3);
  std::size_t far = 0, near = 0;
  for (std::size_t i = 0; i < thin.count; ++i) (thin.px[i] > 2.0f ? far : near) += 1;
  EXPECT_EQ(far, 1u) << "the tiny component is one cell: one point of it";
  EXPECT_GT(near, 1000u);
}

TEST(SurfelLod, ThinnedPointsKeepTheirAttributesAndGetFootprintFactors) {
  PointSet ps = bench::clifford_torus(50000, 9);
  std::vector<float> t(ps.size()), d(ps.size());
  for (std::size_t i = 0; i < ps.size(); ++i) t[i] = ps.point(i)[0] + 2 * ps.point(i)[1], d[i] = ps.point(i)[3];
  const SplatPoints s = make_splat_points(ps, t, d);
  const SplatPoints thin = thin_surfels(s, 0.04);
  const std::vector<uint32_t> kept = lod_select(s, 0.04);
  ASSERT_EQ(thin.count, kept.size());
  EXPECT_NE(thin.id, s.id);
  EXPECT_TRUE(thin.radius.empty());
  ASSERT_EQ(thin.radius_scale.size(), thin.count);
  for (std::size_t j = 0; j < thin.count; ++j) {
    const uint32_t i = kept[j];
    EXPECT_EQ(thin.px[j], s.px[i]);
    EXPECT_EQ(thin.bw[j], s.bw[i]);
    EXPECT_EQ(thin.t[j], s.t[i]);
    EXPECT_EQ(thin.d[j], s.d[i]);
    EXPECT_GE(thin.radius_scale[j], static_cast<float>(kLodFootprint));
    EXPECT_LE(thin.radius_scale[j], 1.0f);
  }
}

TEST(SurfelLod, APointFilesRadiiMergeOverEachCell) {
  // Nine points in one cell of side 1 (at its centre and around it), radii 1..9, and one point
  // alone in another cell.
  PointSet ps;
  ps.dim = 4, ps.tangent_dim = 2;
  auto add = [&](float x, float y, float r) {
    const float p[12] = {x, y, 0.5f, 0.5f, 1, 0, 0, 0, 0, 1, 0, 0};
    ps.data.insert(ps.data.end(), p, p + 12);
    ps.radius.push_back(r);
  };
  for (int k = 0; k < 9; ++k) add(0.1f + 0.1f * static_cast<float>(k), 0.5f - 0.01f * static_cast<float>(k % 3), float(k + 1));
  add(5.5f, 5.5f, 2.0f);
  const SplatPoints s = make_splat_points(ps, {}, {});
  const SplatPoints thin = thin_surfels(s, 1.0);
  ASSERT_EQ(thin.count, 2u);
  ASSERT_EQ(thin.radius.size(), 2u);
  EXPECT_TRUE(thin.radius_scale.empty());
  EXPECT_FLOAT_EQ(thin.px[0], 0.5f) << "the point nearest the centre (0.5, 0.5, 0.5, 0.5)";
  double sum = 0;
  for (int k = 1; k <= 9; ++k) sum += k * k;
  // Its parent cell (side 2) holds its 9 points in one occupied cell: factor max(footprint, 1/3).
  EXPECT_NEAR(thin.radius[0], std::max(kLodFootprint, 1.0 / 3.0) * std::sqrt(sum), 1e-4);
  EXPECT_NEAR(thin.radius[1], 2.0, 1e-5) << "alone in its cell: its own radius, factor 1";
}

TEST(SurfelLod, NonFinitePointsAreDroppedAndEmptySetsStayEmpty) {
  PointSet ps = bench::clifford_torus(1000, 2);
  ps.point(10)[2] = std::numeric_limits<float>::quiet_NaN();
  const SplatPoints s = make_splat_points(ps, {}, {});
  const std::vector<uint32_t> kept = lod_select(s, 1e-6);  // every point its own cell
  EXPECT_EQ(kept.size(), 999u);
  EXPECT_EQ(std::count(kept.begin(), kept.end(), 10u), 0);
  const SplatPoints none = thin_surfels(make_splat_points(PointSet{}, {}, {}), 0.1);
  EXPECT_EQ(none.count, 0u);
  EXPECT_THROW(lod_select(s, 0.0), std::invalid_argument);
  EXPECT_THROW(lod_select(s, std::numeric_limits<double>::quiet_NaN()), std::invalid_argument);
}

TEST(SurfelLod, TheCellSideFollowsTheDensityAndThePixel) {
  const SplatPoints dense = torus(400000, 1), sparse = torus(25000, 1);
  const double pixel = 0.01;
  const double hd = lod_cell_side(dense, pixel), hs = lod_cell_side(sparse, pixel);
  EXPECT_GE(hd, kLodMinCellPixels * pixel);
  EXPECT_LE(hs, 8 * kLodMinCellPixels * pixel);
  EXPECT_GT(hs, hd) << "a sparser sample needs larger cells for the same points per cell";
  // About kLodPointsPerCell points per occupied cell at the side chosen (within the interpolation).
  const double mean = double(dense.count) / double(lod_select(dense, hd).size());
  EXPECT_NEAR(mean, kLodPointsPerCell, 0.35 * kLodPointsPerCell);
  // A pixel so large that the floor binds: the side is the floor.
  EXPECT_DOUBLE_EQ(lod_cell_side(dense, 0.2), kLodMinCellPixels * 0.2);
  // World units per pixel of an orthographic view.
  View v;
  v.width = 2048, v.height = 1024, v.scale = 2.0;
  EXPECT_DOUBLE_EQ(world_per_pixel(v), 2.0 * kScreenHalfExtent / (2.0 * 1024));
}

}  // namespace
}  // namespace surf4
