// The view of docs/DESIGN.md §5: plane rotations, their product in the order given there,
// orthogonality and determinant 1, observer vectors as rows, and fit-to-image.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "core/view/view.h"

namespace surf4 {
namespace {

double det4(const Mat4d& m) {
  // Laplace along the first row, in double: the reference for these tests only.
  auto det3 = [&](int skip) {
    int c[3], k = 0;
    for (int j = 0; j < 4; ++j)
      if (j != skip) c[k++] = j;
    return m[1][c[0]] * (m[2][c[1]] * m[3][c[2]] - m[2][c[2]] * m[3][c[1]]) -
           m[1][c[1]] * (m[2][c[0]] * m[3][c[2]] - m[2][c[2]] * m[3][c[0]]) +
           m[1][c[2]] * (m[2][c[0]] * m[3][c[1]] - m[2][c[1]] * m[3][c[0]]);
  };
  return m[0][0] * det3(0) - m[0][1] * det3(1) + m[0][2] * det3(2) - m[0][3] * det3(3);
}

TEST(ViewRotation, PlaneRotationEntriesFollowTheSpec) {
  const double t = 0.3;
  const Mat4d r = plane_rotation(1, 2, t);  // Ryz
  EXPECT_DOUBLE_EQ(r[1][1], std::cos(t));
  EXPECT_DOUBLE_EQ(r[2][2], std::cos(t));
  EXPECT_DOUBLE_EQ(r[1][2], -std::sin(t));
  EXPECT_DOUBLE_EQ(r[2][1], std::sin(t));
  EXPECT_DOUBLE_EQ(r[0][0], 1.0);
  EXPECT_DOUBLE_EQ(r[3][3], 1.0);
  EXPECT_DOUBLE_EQ(r[0][1], 0.0);
}

TEST(ViewRotation, OrthogonalWithDeterminantOne) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> deg(-360.0, 360.0);
  for (int trial = 0; trial < 50; ++trial) {
    std::array<double, 6> a;
    for (double& x : a) x = deg(rng);
    const Mat4d r = view_rotation(a);
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) {
        double s = 0;
        for (int k = 0; k < 4; ++k) s += r[i][k] * r[j][k];
        EXPECT_NEAR(s, i == j ? 1.0 : 0.0, 1e-13);
      }
    EXPECT_NEAR(det4(r), 1.0, 1e-13);
  }
}

TEST(ViewRotation, ProductInTheSpecOrder) {
  const std::array<double, 6> a = {10, 20, 30, 40, 50, 60};
  constexpr double d = std::numbers::pi / 180;
  Mat4d expected = identity4();
  // R = Rxy(θ6)·Ryz(θ5)·Rxy(θ4)·Rzw(θ3)·Ryz(θ2)·Rxy(θ1)
  for (const Mat4d& f : {plane_rotation(0, 1, a[5] * d), plane_rotation(1, 2, a[4] * d), plane_rotation(0, 1, a[3] * d),
                         plane_rotation(2, 3, a[2] * d), plane_rotation(1, 2, a[1] * d), plane_rotation(0, 1, a[0] * d)})
    expected = multiply(expected, f);
  const Mat4d r = view_rotation(a);
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) EXPECT_NEAR(r[i][j], expected[i][j], 1e-15);
  // The factors do not commute (Ryz and Rxy share the y axis), so the order matters:
  const Mat4d p = multiply(plane_rotation(1, 2, 0.5), plane_rotation(0, 1, 0.7));
  const Mat4d q = multiply(plane_rotation(0, 1, 0.7), plane_rotation(1, 2, 0.5));
  double diff = 0;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) diff += std::abs(p[i][j] - q[i][j]);
  EXPECT_GT(diff, 0.1);
}

TEST(ViewRotation, SingleAngleRotatesItsPlane) {
  // θ3 alone is Rzw: x and y stay on screen, z and w turn into each other.
  const Mat4d r = view_rotation({0, 0, 90, 0, 0, 0});
  EXPECT_NEAR(r[2][3], -1.0, 1e-15);
  EXPECT_NEAR(r[3][2], 1.0, 1e-15);
  EXPECT_NEAR(r[0][0], 1.0, 1e-15);
  EXPECT_NEAR(r[1][1], 1.0, 1e-15);
}

TEST(ViewRotation, ObserverVectorsAreRows) {
  View v;
  v.rotation = view_rotation({12, 34, 56, 78, 90, 11});
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(v.m1()[k], v.rotation[0][k]);
    EXPECT_EQ(v.m2()[k], v.rotation[1][k]);
    EXPECT_EQ(v.r2()[k], v.rotation[2][k]);  // Z: second observer vector
    EXPECT_EQ(v.r1()[k], v.rotation[3][k]);  // W: first observer vector
  }
}

TEST(ViewFit, CentresAndFillsTheImage) {
  PointSet ps;
  // Four points whose projections (identity view) span x in [1, 3], y in [-1, 0].
  const float pts[4][4] = {{1, -1, 5, 7}, {3, 0, -2, 1}, {2, -0.5f, 0, 0}, {1, 0, 9, -9}};
  for (auto& p : pts) {
    for (int k = 0; k < 4; ++k) ps.data.push_back(p[k]);
    for (int k = 0; k < 8; ++k) ps.data.push_back(0.0f);
  }
  ViewSpec spec;
  spec.width = 200;
  spec.height = 100;
  const View v = resolve_view(spec, &ps);
  // The projected centre is the box centre (2, -0.5).
  const auto c = v.project({2, -0.5, 0, 0});
  EXPECT_NEAR(c[0], 0.0, 1e-12);
  EXPECT_NEAR(c[1], 0.0, 1e-12);
  // The tighter axis reaches kFitMargin in NDC, the other stays inside.
  const auto ns = v.ndc_scale();
  const auto hi = v.project({3, 0, 0, 0});
  EXPECT_LE(std::abs(hi[0] * ns[0]), kFitMargin + 1e-12);
  EXPECT_LE(std::abs(hi[1] * ns[1]), kFitMargin + 1e-12);
  EXPECT_NEAR(std::max(std::abs(hi[0] * ns[0]), std::abs(hi[1] * ns[1])), kFitMargin, 1e-12);
}

TEST(ViewFit, ExplicitScaleAndCenterAreKept) {
  ViewSpec spec;
  spec.fit = false;
  spec.scale = 2.5;
  spec.center = {1, 2, 3, 4};
  const View v = resolve_view(spec, nullptr);
  EXPECT_EQ(v.scale, 2.5);
  EXPECT_EQ(v.center[3], 4.0);
}

}  // namespace
}  // namespace surf4
