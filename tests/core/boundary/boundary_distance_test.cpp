// Tests of BoundaryDistance on closed-form boundary samples: exact D of the cut cylinder, preset
// a against brute force, the radius cap, D = inf, clipping, n = 3, thread/order independence.
#include "core/boundary/boundary_distance.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <span>
#include <vector>

#include "tests/core/boundary/boundary_test_support.h"

namespace surf4 {
namespace {

using namespace surf4::testing;
constexpr double kInf = std::numeric_limits<double>::infinity();
const Box kDomain = Box::cube(4, -2, 2);

std::vector<float> all_distances(const BoundaryDistance& bd, const PointSet& ps, double r) {
  std::vector<float> out(ps.size(), -1.0f);
  bd.distances(ps, r, out.data());
  return out;
}

TEST(BoundaryDistance, CylinderAgainstTheExactDistance) {
  const double h = 0.02;
  const auto bd = BoundaryDistance::from_samples(kDomain, cylinder_boundary(h, 1));
  EXPECT_TRUE(bd.has_boundary());
  EXPECT_EQ(bd.sample_count(), 2u * static_cast<std::size_t>(std::ceil(2 * kPi / h)));
  const PointSet ps = cylinder_points(20000, 2);
  const auto d = all_distances(bd, ps, kInf);
  double max_err = 0;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    const double exact = cylinder_distance(ps.point(i)[3]);
    max_err = std::max(max_err, std::fabs(d[i] - exact));
  }
  // Segments p ± h·t on a unit circle: within h²/2 = 2e-4 of the curve (plus float rounding).
  EXPECT_LT(max_err, 2.2e-4) << max_err;
  std::printf("cylinder: max |D_est - D| = %.3g\n", max_err);

  // Bare points at the same spacing: never below the true distance, at most h/2 above, and
  // clearly worse than segments — the reason for segments.
  const auto bare = BoundaryDistance::from_samples(kDomain, cylinder_boundary(h, 1, false));
  const auto db = all_distances(bare, ps, kInf);
  double max_over = 0, max_under = 0;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    const double exact = cylinder_distance(ps.point(i)[3]);
    max_over = std::max(max_over, db[i] - exact);
    max_under = std::max(max_under, exact - db[i]);
  }
  EXPECT_LT(max_under, 1e-5);
  EXPECT_LT(max_over, h / 2);
  EXPECT_GT(max_over, 5 * max_err);
  std::printf("cylinder, bare points: D_est - D in [%.3g, %.3g]\n", -max_under, max_over);
}

TEST(BoundaryDistance, EqualsBruteForceOverTheSameSegments) {
  const double h = 0.05;
  const auto facets = cylinder_boundary(h, 3);
  // The same segments the index holds (the circles lie inside the facets: no clipping).
  struct Seg4 {
    int axis;
    float value;
    Segment3 s;
  };
  std::vector<Seg4> segs;
  for (const auto& f : facets)
    for (std::size_t i = 0; i < f.samples.size(); ++i) {
      const float* p = f.samples.point(i);
      const float* t = f.samples.tangent(i, 0);
      const float hf = static_cast<float>(f.half_length);
      Seg4 s{f.axis, static_cast<float>(f.value), {}};
      for (int k = 0; k < 3; ++k) s.s.a[k] = p[k] - hf * t[k], s.s.b[k] = p[k] + hf * t[k];
      segs.push_back(s);
    }
  const auto bd = BoundaryDistance::from_samples(kDomain, facets);
  // Points anywhere in the box, not just on S: the search must be exact for any query.
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> u(-2, 2);
  PointSet ps;
  ps.data.resize(3000 * 12);
  for (std::size_t i = 0; i < 3000; ++i)
    for (int j = 0; j < 4; ++j) ps.point(i)[j] = u(rng);
  for (double r : {kInf, 1.0, 0.25}) {
    const auto d = all_distances(bd, ps, r);
    for (std::size_t i = 0; i < ps.size(); ++i) {
      const float* p = ps.point(i);
      float best = kInf;
      for (const Seg4& s : segs) {
        const float off = p[s.axis] - s.value;
        best = std::min(best, off * off + squared_distance(s.s, p));
      }
      const float want = std::min(std::sqrt(best), static_cast<float>(r));
      // The index computes the segment distance in R4 with a reciprocal; this loop in R3 plus
      // the offset with a division: equal up to a few ulps, never a different segment.
      ASSERT_NEAR(d[i], want, 4e-7f * want) << "point " << i << " radius " << r;
    }
  }
}

TEST(BoundaryDistance, RadiusCap) {
  const auto bd = BoundaryDistance::from_samples(kDomain, cylinder_boundary(0.01, 5));
  const PointSet ps = cylinder_points(20000, 6);
  const double R = 0.25;
  const auto d = all_distances(bd, ps, R);
  int capped = 0;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    const double exact = cylinder_distance(ps.point(i)[3]);
    ASSERT_LE(d[i], static_cast<float>(R));
    if (exact > R + 1e-3) {
      ASSERT_EQ(d[i], static_cast<float>(R));  // exactly R: fb = min(1, kb·R) = 1
      ++capped;
    } else {
      ASSERT_NEAR(d[i], std::min(exact, R), 1e-4);
    }
  }
  EXPECT_GT(capped, 15000);
  EXPECT_EQ(bd.distance(ps.point(0), R), d[0]);
}

TEST(BoundaryDistance, NoBoundaryIsInfinity) {
  // The Clifford torus has no boundary in [-2,2]^4: no facet has samples.
  const BoundaryDistance none = BoundaryDistance::from_samples(kDomain, {});
  const BoundaryDistance defaulted;
  PointSet ps;
  for (int i = 0; i < 100; ++i) {
    const double a = 0.1 * i, b = 0.37 * i;
    const float p[12] = {float(std::cos(a)), float(std::sin(a)), float(std::cos(b)), float(std::sin(b))};
    ps.data.insert(ps.data.end(), p, p + 12);
  }
  for (const BoundaryDistance* bd : {&none, &defaulted}) {
    EXPECT_FALSE(bd->has_boundary());
    EXPECT_EQ(bd->sample_count(), 0u);
    for (float v : all_distances(*bd, ps, kInf)) EXPECT_EQ(v, std::numeric_limits<float>::infinity());
    for (float v : all_distances(*bd, ps, 0.5)) EXPECT_EQ(v, 0.5f);
  }
  // Facets whose samples all lie outside the box count as no boundary too.
  FacetSamples off;
  off.axis = 0;
  off.value = 2.0;
  off.samples.tangent_dim = 0;
  off.samples.data = {2.0f, 3.0f, 0.0f, 0.0f};
  const auto outside = BoundaryDistance::from_samples(kDomain, {off});
  EXPECT_FALSE(outside.has_boundary());
}

TEST(BoundaryDistance, SegmentsAreClippedToTheFacet) {
  FacetSamples f;
  f.axis = 3;
  f.value = 2.0;
  f.half_length = 0.1;
  f.samples.tangent_dim = 1;
  f.samples.data = {1.99f, 0, 0, 2, 1, 0, 0, 0};  // its segment would reach x = 2.09
  const auto bd = BoundaryDistance::from_samples(kDomain, {f});
  const float p[4] = {2.05f, 0, 0, 2};
  EXPECT_NEAR(bd.distance(p, kInf), 0.05, 1e-4);  // the facet box grows by 1e-5 of its side
  const float q[4] = {1.9f, 0, 0, 2};
  EXPECT_NEAR(bd.distance(q, kInf), 0.0, 1e-6);
}

TEST(BoundaryDistance, GraphAAgainstDenseBruteForce) {
  // Preset a's boundary: curves on the facets x = ±2 and y = ±2 only (on z, w = ±2 the
  // graph leaves the box).
  const double h = 0.02;
  const auto facets = graph_a_boundary(h);
  for (const auto& f : facets) EXPECT_LT(f.axis, 2);
  EXPECT_EQ(facets.size(), 4u);
  const auto bd = BoundaryDistance::from_samples(kDomain, facets);
  const auto ref = graph_a_boundary_dense(2e-4);
  const PointSet ps = graph_a_points(20000, 8);
  const auto d = all_distances(bd, ps, kInf);
  const auto d1 = all_distances(bd, ps, 1.0);
  double max_err = 0;
  for (std::size_t i = 0; i < ps.size(); i += 50) {
    const double exact = brute_distance(ps.point(i), ref);
    max_err = std::max(max_err, std::fabs(d[i] - exact));
    ASSERT_NEAR(d1[i], std::min(exact, 1.0), std::max(max_err, 1e-6) + 1e-7);
  }
  // The reference is 2e-4 apart (<= 1e-4 off); segments of h = 0.02 on curves of O(1)
  // curvature are within ~h²/2 = 2e-4; bare points would be ~h/2 = 1e-2 off.
  EXPECT_LT(max_err, 2e-4) << max_err;
  std::printf("graph a: max |D_est - D| = %.3g\n", max_err);
}

TEST(BoundaryDistance, ThreeDimensions) {
  // A cylinder in R3 cut by [-2,2]^3: boundary circles on z = ±2, D = 2 − |z|.
  const Box dom = Box::cube(3, -2, 2);
  std::vector<FacetSamples> facets;
  for (double v : {-2.0, 2.0}) {
    FacetSamples f;
    f.axis = 2;
    f.value = v;
    f.half_length = 0.02;
    f.samples.dim = 3;
    f.samples.tangent_dim = 1;
    for (int k = 0; k < 400; ++k) {
      const double t = 2 * kPi * k / 400;
      const float p[6] = {float(std::cos(t)), float(std::sin(t)), float(v), float(-std::sin(t)), float(std::cos(t)), 0};
      f.samples.data.insert(f.samples.data.end(), p, p + 6);
    }
    facets.push_back(std::move(f));
  }
  const auto bd = BoundaryDistance::from_samples(dom, facets);
  EXPECT_EQ(bd.dim(), 3);
  PointSet ps;
  ps.dim = 3;
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(0, 2 * kPi), z(-2, 2);
  for (int i = 0; i < 2000; ++i) {
    const double t = u(rng), zz = z(rng);
    const float p[9] = {float(std::cos(t)), float(std::sin(t)), float(zz)};
    ps.data.insert(ps.data.end(), p, p + 9);
  }
  const auto d = all_distances(bd, ps, kInf);
  for (std::size_t i = 0; i < ps.size(); ++i) ASSERT_NEAR(d[i], 2 - std::fabs(ps.point(i)[2]), 3e-4);
}

TEST(BoundaryDistance, SameResultForAnyThreadCountAndOrder) {
  const auto facets = graph_a_boundary(0.02);
  const auto bd1 = BoundaryDistance::from_samples(kDomain, facets, 1);
  const auto bd2 = BoundaryDistance::from_samples(kDomain, facets, 2);
  const auto bd0 = BoundaryDistance::from_samples(kDomain, facets, 0);
  PointSet ps = graph_a_points(30000, 10);
  for (double r : {1.0, 0.25, kInf}) {
    const auto a = all_distances(bd1, ps, r);
    EXPECT_EQ(a, all_distances(bd2, ps, r));
    EXPECT_EQ(a, all_distances(bd0, ps, r));
    // Reversed order: the warm start changes, the answers must not.
    PointSet rev = ps;
    for (std::size_t i = 0; i < ps.size(); ++i)
      std::copy(ps.point(i), ps.point(i) + 12, rev.point(ps.size() - 1 - i));
    auto b = all_distances(bd2, rev, r);
    std::reverse(b.begin(), b.end());
    EXPECT_EQ(a, b);
    // A random order is visited along a Morton curve instead: the same answers again.
    std::vector<std::size_t> perm(ps.size());
    for (std::size_t i = 0; i < perm.size(); ++i) perm[i] = i;
    std::shuffle(perm.begin(), perm.end(), std::mt19937(11));
    PointSet shuffled = ps;
    for (std::size_t i = 0; i < ps.size(); ++i) std::copy(ps.point(perm[i]), ps.point(perm[i]) + 12, shuffled.point(i));
    const auto c = all_distances(bd2, shuffled, r);
    for (std::size_t i = 0; i < ps.size(); ++i) ASSERT_EQ(c[i], a[perm[i]]) << i;
  }
}

// The distances of a list of the points are the full set's there, bit for bit, in leaf order and
// in a shuffled (Morton-visited) order; the other entries are left alone; a bad list is refused.
TEST(BoundaryDistance, AListOfThePointsGetsTheFullSetsDistancesThere) {
  const auto bd = BoundaryDistance::from_samples(kDomain, graph_a_boundary(0.02), 2);
  PointSet ps = graph_a_points(30000, 10);
  PointSet shuffled = ps;
  std::vector<std::size_t> perm(ps.size());
  for (std::size_t i = 0; i < perm.size(); ++i) perm[i] = i;
  std::shuffle(perm.begin(), perm.end(), std::mt19937(5));
  for (std::size_t i = 0; i < ps.size(); ++i) std::copy(ps.point(perm[i]), ps.point(perm[i]) + 12, shuffled.point(i));
  for (const PointSet* set : {&ps, &shuffled}) {
    std::vector<uint32_t> only;
    for (uint32_t i = 0; i < set->size(); ++i)
      if (i % 7 == 0 || i % 5 == 1) only.push_back(i);
    for (double r : {0.25, kInf}) {
      const auto all = all_distances(bd, *set, r);
      std::vector<float> some(set->size(), -1.0f);
      bd.distances(*set, only, r, some.data());
      std::size_t at = 0;
      for (std::size_t i = 0; i < set->size(); ++i) {
        if (at < only.size() && only[at] == i) {
          ASSERT_EQ(some[i], all[i]) << i;
          ++at;
        } else {
          ASSERT_EQ(some[i], -1.0f) << "point " << i << " is not in the list but was written";
        }
      }
    }
  }
  std::vector<float> out(ps.size());
  const std::vector<uint32_t> unordered = {3, 2}, beyond = {1, static_cast<uint32_t>(ps.size())};
  EXPECT_THROW(bd.distances(ps, unordered, 1.0, out.data()), std::invalid_argument);
  EXPECT_THROW(bd.distances(ps, beyond, 1.0, out.data()), std::invalid_argument);
  bd.distances(ps, std::span<const uint32_t>{}, 1.0, out.data());  // an empty list: nothing to do
}

TEST(BoundaryDistance, RejectsBadInput) {
  const auto bd = BoundaryDistance::from_samples(kDomain, cylinder_boundary(0.1, 1));
  PointSet ps;
  ps.dim = 3;
  ps.data.resize(9);
  float out[1];
  EXPECT_THROW(bd.distances(ps, 1.0, out), std::invalid_argument);
  FacetSamples f;
  f.axis = 7;
  EXPECT_THROW(BoundaryDistance::from_samples(kDomain, {f}), std::invalid_argument);
  f.axis = 1;
  f.value = 1.5;  // not a facet of the box
  EXPECT_THROW(BoundaryDistance::from_samples(kDomain, {f}), std::invalid_argument);
  EXPECT_THROW(BoundaryDistance::from_samples(Box::cube(5, -1, 1), {}), std::invalid_argument);
  PointSet good = cylinder_points(1, 1);
  EXPECT_THROW(bd.distances(good, -1.0, out), std::invalid_argument);
  EXPECT_THROW(bd.distances(good, std::nan(""), out), std::invalid_argument);
}

TEST(BoundaryDistance, NonFinitePointsGetNaNAndSpoilNothing) {
  const auto bd = BoundaryDistance::from_samples(kDomain, cylinder_boundary(0.02, 1));
  PointSet ps = cylinder_points(64, 3);
  const auto clean = all_distances(bd, ps, 1.0);
  ps.point(10)[2] = std::numeric_limits<float>::quiet_NaN();
  ps.point(20)[0] = std::numeric_limits<float>::infinity();
  const auto d = all_distances(bd, ps, 1.0);
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (i == 10 || i == 20) EXPECT_TRUE(std::isnan(d[i]));
    else EXPECT_EQ(d[i], clean[i]) << i;  // its neighbours in the same group are unaffected
  }
  const BoundaryDistance none;
  const auto dn = all_distances(none, ps, 1.0);
  EXPECT_TRUE(std::isnan(dn[10]));
  EXPECT_EQ(dn[11], 1.0f);
}

}  // namespace
}  // namespace surf4
