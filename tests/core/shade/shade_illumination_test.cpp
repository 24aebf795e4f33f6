// The shared shading source compiled as C++: the illumination of docs/DESIGN.md §6 on
// hand-built frames, the determinant identity, the written-out pow/exp2/log2, and the colormap
// lookup.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <utility>
#include <vector>

#include "core/shade/colormap.h"
#include "core/shade/point_attributes.h"
#include "core/shade/shading.h"
#include "core/view/view.h"

namespace surf4::shade {
namespace {

vec4 row(const View& v, int i) {
  return vec4(float(v.rotation[i][0]), float(v.rotation[i][1]), float(v.rotation[i][2]), float(v.rotation[i][3]));
}

Surf4Shading shading_for(const View& v, float ia, float ks, float ki, float kb) {
  Illumination l{ia, ks, ki, kb};
  return shading_uniforms(v, l, 0.0, 1.0);
}

View some_view() {
  View v;
  v.rotation = view_rotation({31, -17, 58, 12, 77, -40});
  return v;
}

constexpr float kNone = std::numeric_limits<float>::infinity();

TEST(ShadeIllumination, PlaneContainingTheObserversIsDark) {
  const View v = some_view();
  const Surf4Shading s = shading_for(v, 0.2f, 2.0f, 8.0f, 1.0f);
  const vec4 r1 = row(v, 3), r2 = row(v, 2);
  // Tangent plane = span(r1, r2): cos α1 = cos α2 = 1, so Is = 0; det[r1 r2 r1 r2] = 0, so fs = 0.
  EXPECT_NEAR(surf4_cos2_to_plane(r1, r1, r2), 1.0f, 1e-6f);
  EXPECT_NEAR(surf4_cos2_to_plane(r2, r1, r2), 1.0f, 1e-6f);
  EXPECT_NEAR(surf4_det_frame_observers(r1, r2, r1, r2), 0.0f, 1e-6f);
  EXPECT_NEAR(surf4_pow01(1.0f - 1.0f, 2.0f), 0.0f, 0.0f);
  EXPECT_NEAR(surf4_illumination(r1, r2, kNone, s), 0.2f, 1e-6f);  // ambient only
}

TEST(ShadeIllumination, PlaneOrthogonalToTheObserversIsFullyLit) {
  const View v = some_view();
  const vec4 m1 = row(v, 0), m2 = row(v, 1);
  for (float ki : {0.25f, 0.6f, 1.0f, 8.0f}) {
    const Surf4Shading s = shading_for(v, 0.1f, 3.0f, ki, 1.0f);
    // Tangent plane = span(m1, m2) = the screen: cos α = 0, Is = 1, |det| = 1, fs = min(1, ki).
    EXPECT_NEAR(surf4_cos2_to_plane(s.r1, m1, m2), 0.0f, 1e-6f);
    EXPECT_NEAR(std::abs(surf4_det_frame_observers(m1, m2, s.r1, s.r2)), 1.0f, 1e-6f);
    const float expected = std::min(1.0f, 0.1f + std::min(1.0f, ki));
    EXPECT_NEAR(surf4_illumination(m1, m2, kNone, s), expected, 1e-6f) << "ki " << ki;
  }
}

TEST(ShadeIllumination, BoundaryFactor) {
  const View v = some_view();
  const vec4 m1 = row(v, 0), m2 = row(v, 1);
  const Surf4Shading s = shading_for(v, 0.0f, 1.0f, 100.0f, 4.0f);  // Is = fs = 1 on the screen plane
  EXPECT_NEAR(surf4_illumination(m1, m2, 0.1f, s), 0.4f, 1e-6f);   // fb = kb·D
  EXPECT_NEAR(surf4_illumination(m1, m2, 0.5f, s), 1.0f, 1e-6f);   // fb = min(1, 2)
  EXPECT_NEAR(surf4_illumination(m1, m2, 0.0f, s), 0.0f, 1e-6f);   // on the boundary
  EXPECT_NEAR(surf4_illumination(m1, m2, kNone, s), 1.0f, 1e-6f);  // no boundary
  const Surf4Shading off = shading_for(v, 0.0f, 1.0f, 100.0f, 0.0f);
  EXPECT_NEAR(surf4_illumination(m1, m2, kNone, off), 1.0f, 1e-6f);  // kb = 0 with D = ∞: no NaN
}

TEST(ShadeIllumination, ClampedToOne) {
  const View v = some_view();
  const vec4 m1 = row(v, 0), m2 = row(v, 1);
  EXPECT_EQ(surf4_illumination(m1, m2, kNone, shading_for(v, 0.9f, 1.0f, 1.0f, 1.0f)), 1.0f);
}

// A random orthonormal basis of R4 (Gram–Schmidt on Gaussian vectors), as columns e[0..3].
void random_basis(std::mt19937& rng, double e[4][4]) {
  std::normal_distribution<double> g;
  for (int i = 0; i < 4; ++i) {
    for (int k = 0; k < 4; ++k) e[i][k] = g(rng);
    for (int j = 0; j < i; ++j) {
      double d = 0;
      for (int k = 0; k < 4; ++k) d += e[i][k] * e[j][k];
      for (int k = 0; k < 4; ++k) e[i][k] -= d * e[j][k];
    }
    double n = 0;
    for (int k = 0; k < 4; ++k) n += e[i][k] * e[i][k];
    for (int k = 0; k < 4; ++k) e[i][k] /= std::sqrt(n);
  }
}

vec4 f4(const double* a) { return vec4(float(a[0]), float(a[1]), float(a[2]), float(a[3])); }

TEST(ShadeIllumination, SilhouetteDeterminantEqualsTheNormalForm) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> deg(-180, 180);
  for (int trial = 0; trial < 200; ++trial) {
    double e[4][4];
    random_basis(rng, e);  // v1 v2 tangent, n1 n2 normal
    View v;
    v.rotation = view_rotation({deg(rng), deg(rng), deg(rng), deg(rng), deg(rng), deg(rng)});
    const vec4 v1 = f4(e[0]), v2 = f4(e[1]), n1 = f4(e[2]), n2 = f4(e[3]);
    const vec4 m1 = row(v, 0), m2 = row(v, 1), r2 = row(v, 2), r1 = row(v, 3);
    const float a = std::abs(surf4_det_frame_observers(v1, v2, r1, r2));
    const float b = std::abs(surf4_det_frame_observers(n1, n2, m1, m2));
    EXPECT_NEAR(a, b, 2e-6f);
  }
}

TEST(ShadeIllumination, DeterminantMatchesCofactorExpansion) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 100; ++trial) {
    double c[4][4];  // columns
    for (auto& col : c)
      for (double& x : col) x = u(rng);
    glm::dmat4 m;
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 4; ++i) m[j][i] = c[j][i];
    const double ref = glm::determinant(m);
    const float got = surf4_det_frame_observers(f4(c[0]), f4(c[1]), f4(c[2]), f4(c[3]));
    EXPECT_NEAR(got, ref, 1e-5);
  }
}

TEST(ShadePow, MatchesLibmToFloatAccuracy) {
  // In float, y = k·log2 x itself rounds by up to ½ ulp(y), a relative error of |y|·2^-24·ln 2
  // in 2^y: the bound grows with |y| as any float pow's would.
  for (float k : {0.5f, 1.0f, 2.0f, 3.0f, 4.0f, 7.3f})
    for (int i = 1; i <= 2000; ++i) {
      const float x = i / 2000.0f;
      const double ref = std::pow(double(x), double(k));
      const double got = surf4_pow01(x, k);
      const double y = std::abs(k * std::log2(double(x)));
      ASSERT_LT(std::abs(got - ref) / ref, 1e-6 + 1.2e-7 * y) << x << "^" << k;
    }
}

TEST(ShadePow, EdgeCases) {
  EXPECT_EQ(surf4_pow01(0.0f, 2.0f), 0.0f);
  EXPECT_EQ(surf4_pow01(0.0f, 0.0f), 1.0f);
  EXPECT_EQ(surf4_pow01(0.37f, 0.0f), 1.0f);
  EXPECT_EQ(surf4_pow01(1.0f, 5.0f), 1.0f);
  EXPECT_EQ(surf4_pow01(std::numeric_limits<float>::quiet_NaN(), 2.0f), 0.0f);
  EXPECT_EQ(surf4_pow01(-0.5f, 2.0f), 0.0f);  // clamped to [0, 1]
  EXPECT_EQ(surf4_pow01(1.5f, 2.0f), 1.0f);
}

TEST(ShadePow, Exp2AndLog2) {
  for (float y = -30.0f; y <= 0.0f; y += 0.173f)
    EXPECT_NEAR(surf4_exp2_nonpositive(y) / std::exp2(double(y)), 1.0, 1e-6) << y;
  for (float x = 1e-6f; x < 1.0f; x *= 1.37f) EXPECT_NEAR(surf4_log2_positive(x), std::log2(double(x)), 2e-6) << x;
}

TEST(ShadeColormap, LookupHitsEntriesAndInterpolates) {
  const Colormap* vir = find_colormap("viridis");
  ASSERT_NE(vir, nullptr);
  const float* table = &vir->table[0].x;
  Surf4Shading s = shading_uniforms(View{}, Illumination{}, -1.0, 1.0);
  const vec4 lo = surf4_colormap(-1.0f, s, table), hi = surf4_colormap(1.0f, s, table);
  EXPECT_FLOAT_EQ(lo.x, 0.267004f);
  EXPECT_FLOAT_EQ(lo.y, 0.004874f);
  EXPECT_FLOAT_EQ(lo.z, 0.329415f);
  EXPECT_FLOAT_EQ(hi.x, vir->table[255].x);
  EXPECT_FLOAT_EQ(hi.z, vir->table[255].z);
  // Clamped outside the range, and -inf (the stand-in for NaN) maps to the low end.
  EXPECT_FLOAT_EQ(surf4_colormap(-7.0f, s, table).x, lo.x);
  EXPECT_FLOAT_EQ(surf4_colormap(-std::numeric_limits<float>::infinity(), s, table).x, lo.x);
  EXPECT_FLOAT_EQ(surf4_colormap(9.0f, s, table).x, hi.x);
  // Halfway between entries 0 and 1: u = 0.5/255, t = -1 + 2u.
  const vec4 mid = surf4_colormap(-1.0f + 1.0f / 255.0f, s, table);
  EXPECT_NEAR(mid.y, 0.5f * (vir->table[0].y + vir->table[1].y), 1e-6f);
}

TEST(ShadeColormap, DegenerateRangeMapsToTheMiddle) {
  const Colormap* gray = find_colormap("gray");
  Surf4Shading s = shading_uniforms(View{}, Illumination{}, 3.0, 3.0);
  EXPECT_NEAR(surf4_colormap(3.0f, s, &gray->table[0].x).x, 0.5f, 1e-6f);
}

TEST(ShadeColormap, AllNamedMapsAreThereAndCyclicOnesWrap) {
  for (const char* name : {"viridis", "magma", "inferno", "plasma", "turbo", "twilight", "hsv", "gray"})
    EXPECT_NE(find_colormap(name), nullptr) << name;
  EXPECT_EQ(find_colormap("jet"), nullptr);
  for (const char* name : {"twilight", "hsv"}) {
    const Colormap* c = find_colormap(name);
    EXPECT_TRUE(c->cyclic);
    EXPECT_NEAR(c->table[0].x, c->table[255].x, 0.01f) << name;
    EXPECT_NEAR(c->table[0].y, c->table[255].y, 0.01f) << name;
  }
  const Colormap* hsv = find_colormap("hsv");
  EXPECT_EQ(hsv->table[0].x, 1.0f);
  EXPECT_EQ(hsv->table[0].y, 0.0f);
  EXPECT_EQ(find_colormap("turbo")->table[0].x, 0.18995f);  // Google's table starts at (0.18995, 0.07176, 0.23217)
}

TEST(ShadeAttributes, BoxDistanceIsThePapersOnTheDefaultDomain) {
  PointSet ps;
  const float p[12] = {0.5f, -1.2f, 1.9f, 0.0f};
  ps.data.assign(p, p + 12);
  const auto d = box_boundary_distance(ps, Box::cube(4, -2, 2));
  EXPECT_NEAR(d[0], 2.1f - 1.9f, 1e-6f);
}

TEST(ShadeAttributes, FiniteRangeSkipsInfinitiesAndNaNAcrossBlocks) {
  // More values than one parallel block, the extremes far apart, non-finite values between.
  std::vector<float> v(300000, 0.25f);
  v[7] = -3.5f;
  v[299990] = 8.0f;
  v[100] = std::numeric_limits<float>::infinity();
  v[200000] = -std::numeric_limits<float>::infinity();
  v[150000] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(finite_range(v), (std::pair<double, double>{-3.5, 8.0}));
  // Nothing finite: {0, 0}; a single value: [v, v].
  const std::vector<float> none = {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()};
  EXPECT_EQ(finite_range(none), (std::pair<double, double>{0.0, 0.0}));
  EXPECT_EQ(finite_range(std::vector<float>{}), (std::pair<double, double>{0.0, 0.0}));
  EXPECT_EQ(finite_range(std::vector<float>{-1.5f}), (std::pair<double, double>{-1.5, -1.5}));
}

}  // namespace
}  // namespace surf4::shade
