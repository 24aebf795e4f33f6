// The surfel radius and density estimate (core/render/surfel.h, docs/DESIGN.md §5 "Surfels")
// against a brute-force reference that follows the header's definition: the grid level and
// cell side h from the Morton codes, the candidates and sites by the hash of the coordinates'
// bits, at each site the k-th nearest candidate over all points (capped at h), each cell's radius
// the mean over its sites (or over the sites of its 3^4 cells, or else each point's own), and
// the density sum over all points at every point for its radius. The radius must agree bit for
// bit (neither the k-th distance nor a cell's sites depend on the search order); the density up
// to the rounding of a sum taken in another order.
#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <map>
#include <numbers>
#include <numeric>
#include <random>
#include <vector>

#include "core/geom/point_set.h"
#include "core/render/splat_points.h"
#include "core/render/surfel.h"
#include "core/shade/shading.h"

namespace surf4 {
namespace {

// The selection rule of the estimate, by a hash of the coordinates' bits: a quarter of the
// points are candidates, a sixteenth (a subset of those) sites.
uint64_t selection_hash(const float p[4]) {
  uint32_t b[4];
  std::memcpy(b, p, sizeof b);
  uint64_t h = 0x9E3779B97F4A7C15ull;
  for (uint32_t v : b) h = (h ^ v) * 0xBF58476D1CE4E5B9ull, h ^= h >> 29;
  return h >> 40;
}
bool is_candidate(const float p[4]) { return selection_hash(p) % 4 == 0; }
bool is_site(const float p[4]) { return selection_hash(p) % 16 == 0; }

uint64_t morton(const uint32_t q[4]) {
  uint64_t code = 0;
  for (int bit = 0; bit < 16; ++bit)
    for (int k = 0; k < 4; ++k) code |= static_cast<uint64_t>((q[k] >> bit) & 1u) << (4 * bit + k);
  return code;
}

struct Reference {
  std::vector<float> radius, density;
};

Reference brute_force(const SplatPoints& P) {
  const std::size_t n = P.count;
  const float* pl[4] = {P.px.data(), P.py.data(), P.pz.data(), P.pw.data()};
  Reference ref{std::vector<float>(n, 0.0f), std::vector<float>(n, 1.0f)};
  std::vector<std::size_t> live;
  std::array<float, 4> lo, hi;
  lo.fill(std::numeric_limits<float>::infinity());
  hi.fill(-std::numeric_limits<float>::infinity());
  for (std::size_t i = 0; i < n; ++i) {
    bool ok = true;
    for (int k = 0; k < 4; ++k) ok = ok && std::isfinite(pl[k][i]);
    if (!ok) continue;
    live.push_back(i);
    for (int k = 0; k < 4; ++k) lo[k] = std::min(lo[k], pl[k][i]), hi[k] = std::max(hi[k], pl[k][i]);
  }
  double side = 0;
  for (int k = 0; k < 4; ++k) side = std::max(side, double(hi[k]) - double(lo[k]));
  const std::size_t m = live.size();
  std::vector<uint64_t> codes;
  std::size_t candidates = 0;
  for (std::size_t i : live) {
    uint32_t q[4];
    float p[4];
    for (int k = 0; k < 4; ++k) {
      q[k] = static_cast<uint32_t>(std::clamp((double(pl[k][i]) - lo[k]) * (65535.0 / side), 0.0, 65535.0));
      p[k] = pl[k][i];
    }
    codes.push_back(morton(q));
    candidates += is_candidate(p);
  }
  if (m < 2 || candidates <= static_cast<std::size_t>(kSurfelNeighbours)) return ref;
  // The finest level whose occupied cells hold >= 16 points on average.
  int level = 0;
  for (int j = 16; j >= 1 && level == 0; --j) {
    std::vector<uint64_t> prefixes;
    for (uint64_t c : codes) prefixes.push_back(c >> (4 * (16 - j)));
    std::sort(prefixes.begin(), prefixes.end());
    const std::size_t cells = static_cast<std::size_t>(std::unique(prefixes.begin(), prefixes.end()) - prefixes.begin());
    if (m >= 16 * cells) level = j;
  }
  const double h = side / double(1 << level);
  const float h2 = static_cast<float>(h * h);
  const float scale = std::sqrt(static_cast<float>(double(candidates) / double(m)) / float(kSurfelNeighbours));
  auto rel = [&](std::size_t i, int k) { return pl[k][i] - lo[k]; };
  auto dist2 = [&](std::size_t i, std::size_t j) {
    const float dx = rel(j, 0) - rel(i, 0), dy = rel(j, 1) - rel(i, 1), dz = rel(j, 2) - rel(i, 2), dw = rel(j, 3) - rel(i, 3);
    return ((dx * dx + dy * dy) + dz * dz) + dw * dw;
  };
  auto point_of = [&](std::size_t j, float p[4]) {
    for (int k = 0; k < 4; ++k) p[k] = pl[k][j];
  };
  // Each point's cell, as integer coordinates and as the key that orders the cells.
  std::vector<std::array<int, 4>> cell(n);
  std::vector<uint64_t> code_of(n, 0);
  for (std::size_t a = 0; a < m; ++a) {
    code_of[live[a]] = codes[a];
    for (int k = 0; k < 4; ++k) {
      uint32_t v = 0;
      for (int bit = 0; bit < 16; ++bit) v |= static_cast<uint32_t>((codes[a] >> (4 * bit + k)) & 1u) << bit;
      cell[live[a]][k] = static_cast<int>(v >> (16 - level));
    }
  }
  auto knn = [&](std::size_t i) {
    std::vector<float> d;
    for (std::size_t j : live) {
      float p[4];
      point_of(j, p);
      if (j != i && is_candidate(p)) d.push_back(dist2(i, j));
    }
    float dk = h2;
    if (d.size() >= static_cast<std::size_t>(kSurfelNeighbours)) {
      std::nth_element(d.begin(), d.begin() + (kSurfelNeighbours - 1), d.end());
      dk = std::min(dk, d[kSurfelNeighbours - 1]);
    }
    return std::sqrt(dk) * scale;
  };
  // The sites in the Morton order (ties by index): each cell's sum of their radii, and count.
  std::vector<std::size_t> sites;
  for (std::size_t i : live) {
    float p[4];
    point_of(i, p);
    if (is_site(p)) sites.push_back(i);
  }
  std::sort(sites.begin(), sites.end(), [&](std::size_t a, std::size_t b) {
    return code_of[a] < code_of[b] || (code_of[a] == code_of[b] && a < b);
  });
  std::map<std::array<int, 4>, std::pair<float, int>> cell_sites;
  for (std::size_t j : sites) {
    auto& e = cell_sites[cell[j]];
    e.first += knn(j), e.second += 1;
  }
  for (std::size_t i : live) {
    // The mean over the cell's sites, else over those of its 3^4 cells, else its own k-NN.
    double sum = 0;
    int count = 0;
    if (auto it = cell_sites.find(cell[i]); it != cell_sites.end()) {
      sum = it->second.first, count = it->second.second;
    } else {
      for (const auto& [c, e] : cell_sites) {
        bool near = true;
        for (int k = 0; k < 4; ++k) near = near && std::abs(c[k] - cell[i][k]) <= 1;
        if (near) sum += e.first, count += e.second;
      }
    }
    const float radius = count ? static_cast<float>(sum / double(count)) : knn(i);
    ref.radius[i] = radius;
    const float sigma = std::min(kDefaultSurfelScale * radius, 0.5f * static_cast<float>(h));
    const float inv_s2 = sigma > 0 ? 1.0f / (sigma * sigma) : 0.0f;
    double density = 0;
    for (std::size_t j : live) {
      const float q = dist2(i, j) * inv_s2;
      if (q < 4.0f) density += shade::surf4_surfel_profile(q);
    }
    ref.density[i] = static_cast<float>(density);
  }
  return ref;
}

// A torus in R4 (a 2-D sheet, the estimate's usual input), thickened a little, with a few
// exact duplicates and non-finite points, in random order.
PointSet noisy_torus(std::size_t n, uint64_t seed) {
  PointSet ps;
  ps.data.resize(n * 12);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> angle(0.0, 2.0 * std::numbers::pi), noise(-0.01, 0.01);
  for (std::size_t i = 0; i < n; ++i) {
    const double u = angle(rng), v = angle(rng);
    const float p[12] = {float(std::cos(u) + noise(rng)), float(std::sin(u)), float(std::cos(v)), float(std::sin(v) + noise(rng)),
                         float(-std::sin(u)), float(std::cos(u)), 0.0f, 0.0f,
                         0.0f, 0.0f, float(-std::sin(v)), float(std::cos(v))};
    std::memcpy(ps.point(i), p, sizeof p);
  }
  for (std::size_t i = 0; i + 1 < n; i += 97) std::memcpy(ps.point(i + 1), ps.point(i), 4 * sizeof(float));
  for (std::size_t i = 50; i < n; i += 501) ps.point(i)[i % 4] = std::numeric_limits<float>::quiet_NaN();
  return ps;
}

TEST(SurfelEstimate, MatchesBruteForce) {
  for (const std::size_t n : {std::size_t{1500}, std::size_t{6000}}) {
    const SplatPoints P = make_splat_points(noisy_torus(n, 17 + n), {}, {});
    std::vector<float> radius(P.count), density(P.count);
    estimate_surfel_radii(P, radius.data(), density.data());
    const Reference ref = brute_force(P);
    std::size_t positive = 0;
    for (std::size_t i = 0; i < P.count; ++i) {
      ASSERT_EQ(radius[i], ref.radius[i]) << "n " << n << " point " << i;
      ASSERT_NEAR(density[i], ref.density[i], 1e-5f * std::max(1.0f, ref.density[i])) << "n " << n << " point " << i;
      positive += radius[i] > 0;
    }
    // Not a vacuous agreement: almost every point has a neighbourhood.
    EXPECT_GT(positive, P.count * 9 / 10) << n;
  }
}

// A cloud without a sheet (uniform in a 4-D box), small and large: the same agreement.
TEST(SurfelEstimate, MatchesBruteForceOnAVolumeAndASmallSet) {
  for (const std::size_t n : {std::size_t{400}, std::size_t{3000}}) {
    PointSet ps;
    ps.data.assign(n * 12, 0.0f);
    std::mt19937_64 rng(n);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    for (std::size_t i = 0; i < n; ++i)
      for (int k = 0; k < 4; ++k) ps.point(i)[k] = u(rng);
    const SplatPoints P = make_splat_points(ps, {}, {});
    std::vector<float> radius(P.count), density(P.count);
    estimate_surfel_radii(P, radius.data(), density.data());
    const Reference ref = brute_force(P);
    for (std::size_t i = 0; i < P.count; ++i) {
      ASSERT_EQ(radius[i], ref.radius[i]) << "n " << n << " point " << i;
      ASSERT_NEAR(density[i], ref.density[i], 1e-5f * std::max(1.0f, ref.density[i])) << "n " << n << " point " << i;
    }
  }
}

// A cluster far smaller than the bounding box (two outliers stretch it): the grid's level is
// then beyond 7, where the cell keys need 64 bits, and the radix sort's high digits all differ.
TEST(SurfelEstimate, MatchesBruteForceAtAFineLevel) {
  PointSet ps = noisy_torus(3000, 5);
  for (std::size_t i = 0; i < 3000; ++i)
    for (int k = 0; k < 4; ++k) ps.point(i)[k] = 1.0f + 1e-3f * ps.point(i)[k];
  ps.point(0)[0] = -10.0f, ps.point(1)[1] = 10.0f;
  const SplatPoints P = make_splat_points(ps, {}, {});
  std::vector<float> radius(P.count), density(P.count);
  estimate_surfel_radii(P, radius.data(), density.data());
  const Reference ref = brute_force(P);
  std::size_t positive = 0;
  for (std::size_t i = 0; i < P.count; ++i) {
    ASSERT_EQ(radius[i], ref.radius[i]) << "point " << i;
    ASSERT_NEAR(density[i], ref.density[i], 1e-5f * std::max(1.0f, ref.density[i])) << "point " << i;
    positive += radius[i] > 0;
  }
  EXPECT_GT(positive, P.count * 9 / 10);
  // The cluster's radii are on its own scale, not the box's: about its spacing.
  EXPECT_LT(radius[1000], 1e-3f);
}

// Many points (several blocks of the radix sort and of every parallel pass): the same radii and
// densities for another point order and for one thread. The radius of a point does not depend
// on the order at all unless two distinct points share a Morton code (then a cell's sum of site
// radii may run in another order: rounding), the density up to the rounding of its sum (its
// terms in another order).
TEST(SurfelEstimate, IndependentOfPointOrderAndThreadCount) {
  const std::size_t n = 200000;
  const PointSet ps = noisy_torus(n, 3);
  const SplatPoints P = make_splat_points(ps, {}, {});
  std::vector<float> radius(n), density(n);
  estimate_surfel_radii(P, radius.data(), density.data());

  std::vector<float> radius1(n), density1(n);
  tbb::task_arena one(1);
  one.execute([&] { estimate_surfel_radii(P, radius1.data(), density1.data()); });
  for (std::size_t i = 0; i < n; ++i) {
    ASSERT_EQ(radius1[i], radius[i]) << i;
    ASSERT_EQ(density1[i], density[i]) << i;
  }

  std::vector<std::size_t> perm(n);
  std::iota(perm.begin(), perm.end(), std::size_t{0});
  std::shuffle(perm.begin(), perm.end(), std::mt19937_64(11));
  PointSet shuffled = ps;
  for (std::size_t i = 0; i < n; ++i) std::memcpy(shuffled.point(i), ps.point(perm[i]), 12 * sizeof(float));
  const SplatPoints Q = make_splat_points(shuffled, {}, {});
  std::vector<float> radius2(n), density2(n);
  estimate_surfel_radii(Q, radius2.data(), density2.data());
  std::size_t same = 0, positive = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j = perm[i];
    ASSERT_NEAR(radius2[i], radius[j], 1e-6f * radius[j]) << i;
    ASSERT_NEAR(density2[i], density[j], 1e-5f * density[j]) << i;
    same += radius2[i] == radius[j];
    positive += radius[j] > 0;
  }
  EXPECT_GT(same, n * 99 / 100);
  EXPECT_GT(positive, n * 9 / 10);
}

// A set whose points are all finite takes the estimate's shorter path (no index map of the
// finite points): many points, several blocks of every pass, one thread and many give the same,
// and the same set with a non-finite point appended (the other path) gives its finite points
// the same radii and densities bit for bit, and the appended point radius 0 and density 1.
TEST(SurfelEstimate, AllFinitePointsTakeTheSameResultsAsWithANonFiniteOne) {
  const std::size_t n = 120000;
  PointSet ps = noisy_torus(n, 23);
  for (std::size_t i = 0; i < n; ++i)
    for (int k = 0; k < 4; ++k)
      if (!std::isfinite(ps.point(i)[k])) ps.point(i)[k] = 0.5f;
  const SplatPoints P = make_splat_points(ps, {}, {});
  ASSERT_EQ(P.count, n);
  std::vector<float> radius(n), density(n), radius1(n), density1(n);
  estimate_surfel_radii(P, radius.data(), density.data());
  tbb::task_arena one(1);
  one.execute([&] { estimate_surfel_radii(P, radius1.data(), density1.data()); });
  std::size_t positive = 0;
  for (std::size_t i = 0; i < n; ++i) {
    ASSERT_EQ(radius1[i], radius[i]) << i;
    ASSERT_EQ(density1[i], density[i]) << i;
    positive += radius[i] > 0 && density[i] >= shade::surf4_surfel_profile(0.0f);
  }
  EXPECT_GT(positive, n * 9 / 10);

  PointSet more = ps;
  more.data.resize((n + 1) * 12, 0.0f);
  more.point(n)[0] = std::numeric_limits<float>::infinity();
  const SplatPoints Q = make_splat_points(more, {}, {});
  ASSERT_EQ(Q.count, n + 1);
  std::vector<float> radius2(n + 1, -1.0f), density2(n + 1, -1.0f);
  estimate_surfel_radii(Q, radius2.data(), density2.data());
  for (std::size_t i = 0; i < n; ++i) {
    ASSERT_EQ(radius2[i], radius[i]) << i;
    ASSERT_EQ(density2[i], density[i]) << i;
  }
  EXPECT_EQ(radius2[n], 0.0f);
  EXPECT_EQ(density2[n], 1.0f);
}

// Two tight clusters at opposite corners of the box, one of them exact duplicates at its top
// corner: the finest level (16), where that corner's cell key is all ones (the hash table's
// empty mark; its cell was lost, and its points had no neighbours). The corner's points are no
// candidates (the hash of its coordinates' bits says so), so their radius is the cap and their
// density the sum over the duplicates.
TEST(SurfelEstimate, MatchesBruteForceWithAPointAtTheTopCorner) {
  const float top[4] = {1.5f, 1.5f, 1.5f, 1.5f};
  ASSERT_FALSE(is_candidate(top));
  PointSet ps;
  const std::size_t n = 200;
  ps.data.assign(n * 12, 0.0f);
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<float> jitter(0.0f, 1e-6f);
  for (std::size_t i = 0; i < n; ++i)
    for (int k = 0; k < 4; ++k) ps.point(i)[k] = i < n / 2 ? jitter(rng) : top[k];
  for (int k = 0; k < 4; ++k) ps.point(0)[k] = 0.0f;
  const SplatPoints P = make_splat_points(ps, {}, {});
  std::vector<float> radius(P.count), density(P.count);
  estimate_surfel_radii(P, radius.data(), density.data());
  const Reference ref = brute_force(P);
  for (std::size_t i = 0; i < P.count; ++i) {
    ASSERT_EQ(radius[i], ref.radius[i]) << "point " << i;
    ASSERT_NEAR(density[i], ref.density[i], 1e-5f * std::max(1.0f, ref.density[i])) << "point " << i;
  }
  EXPECT_GT(density[n - 1], 50.0f);
}

}  // namespace
}  // namespace surf4
