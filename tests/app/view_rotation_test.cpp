// The viewer's navigation math (app/view/rotation.h): the Givens decomposition of a 4-D
// rotation into SPEC's six angles gives back the rotation, for angles and for rotations the
// mouse composes; the coordinate-plane views show their planes.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "app/view/rotation.h"

namespace {

using surf4::Mat4d;
using namespace surf4::viewer;

double max_difference(const Mat4d& a, const Mat4d& b) {
  double m = 0;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m = std::max(m, std::abs(a[r][c] - b[r][c]));
  return m;
}

TEST(ViewRotation, DecomposingTheAnglesOfSixRandomTurnsGivesTheRotationBack) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> angle(-180, 180);
  for (int trial = 0; trial < 2000; ++trial) {
    Angles a;
    for (double& x : a) x = angle(rng);
    const Mat4d R = surf4::view_rotation(a);
    const Angles back = decompose_rotation(R);
    for (double x : back) EXPECT_TRUE(x > -180.000001 && x <= 180.000001) << x;
    ASSERT_LT(max_difference(surf4::view_rotation(back), R), 1e-12) << "trial " << trial;
  }
}

TEST(ViewRotation, RotationsComposedInScreenPlanesDecomposeExactlyEnough) {
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> axis(0, 3);
  std::uniform_real_distribution<double> turn(-0.3, 0.3);
  Mat4d R = surf4::identity4();
  for (int step = 0; step < 5000; ++step) {
    int i = axis(rng), j = axis(rng);
    if (i == j) continue;
    R = turn_screen(R, i, j, turn(rng));
    // What the viewer does: its state is the angles, the matrix is made from them.
    const Angles a = tidy_angles(decompose_rotation(R));
    const Mat4d back = surf4::view_rotation(a);
    ASSERT_LT(max_difference(back, R), 1e-8) << "step " << step;
    R = back;
  }
}

TEST(ViewRotation, AQuarterTurnOfTheScreenYTowardsZReadsAsNinetyDegrees) {
  Mat4d R = surf4::identity4();
  for (int k = 0; k < 6; ++k) R = turn_screen(R, 1, 2, M_PI / 12);
  const Angles a = tidy_angles(decompose_rotation(R));
  // Ryz(90) alone: th5 (the decomposition turns the last rows first).
  const Angles expected{0, 0, 0, 0, 90, 0};
  for (int k = 0; k < 6; ++k) EXPECT_EQ(a[k], expected[k]) << k;
}

TEST(ViewRotation, PlaneViewsPutThePlanesAxesOnTheScreen) {
  const int planes[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};
  for (int k = 0; k < 6; ++k) {
    const Mat4d P = plane_view(k);
    // A rotation (orthogonal with determinant 1: a permutation with one sign at most).
    int idx[4];
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c)
        if (P[r][c] != 0) idx[r] = c;
    int inversions = 0;
    for (int x = 0; x < 4; ++x)
      for (int y = x + 1; y < 4; ++y) inversions += idx[x] > idx[y];
    double det = (inversions % 2 ? -1 : 1);
    for (int r = 0; r < 4; ++r) det *= P[r][idx[r]];
    EXPECT_EQ(det, 1) << plane_view_name(k);
    EXPECT_EQ(P[0][planes[k][0]], 1) << plane_view_name(k);
    EXPECT_EQ(P[1][planes[k][1]], 1) << plane_view_name(k);
    const Angles a = decompose_rotation(P);
    EXPECT_LT(max_difference(surf4::view_rotation(a), P), 1e-12) << plane_view_name(k);
  }
  EXPECT_STREQ(plane_view_name(5), "ZW");
}

TEST(ViewRotation, TidyAnglesRoundsAndFoldsIntoTheHalfOpenCircle) {
  const Angles a = tidy_angles({89.99999999999997, -0.0, -180.0, 1e-12, 45.5, 180.0});
  EXPECT_EQ(a[0], 90.0);
  EXPECT_FALSE(std::signbit(a[1]));
  EXPECT_EQ(a[2], 180.0);
  EXPECT_EQ(a[3], 0.0);
  EXPECT_EQ(a[4], 45.5);
  EXPECT_EQ(a[5], 180.0);
}

}  // namespace
