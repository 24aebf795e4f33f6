// Givens decomposition of a 4-D rotation into the six Euler angles of docs/DESIGN.md §5, and
// the screen-space turns of the viewer's mouse and keys.
#include "app/view/rotation.h"

#include <cmath>
#include <numbers>

namespace surf4::viewer {
namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

// The angle of R_ij that zeroes component i of v, moving it into component j (v' = R_ij v).
double zeroing_angle(const Vec4d& v, int i, int j) { return std::atan2(v[i], v[j]); }

Vec4d apply(const Mat4d& M, const Vec4d& v) {
  Vec4d out{};
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) out[r] += M[r][c] * v[c];
  return out;
}

Mat4d transpose(const Mat4d& M) {
  Mat4d t{};
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) t[r][c] = M[c][r];
  return t;
}

}  // namespace

Angles decompose_rotation(const Mat4d& R) {
  // R = A6 A5 A4 A3 A2 A1 (A_k the plane rotation of θk). Row 3 of R·A1ᵀA2ᵀA3ᵀ is e_w exactly
  // when A3 A2 A1 maps the column r1ᵀ (R's row 3) onto e_w: zero its x, then y, then z.
  Angles a{};
  Vec4d v = R[3];
  a[0] = zeroing_angle(v, 0, 1);
  v = apply(plane_rotation(0, 1, a[0]), v);
  a[1] = zeroing_angle(v, 1, 2);
  v = apply(plane_rotation(1, 2, a[1]), v);
  a[2] = zeroing_angle(v, 2, 3);
  const Mat4d A321 = multiply(plane_rotation(2, 3, a[2]), multiply(plane_rotation(1, 2, a[1]), plane_rotation(0, 1, a[0])));
  // M = A6 A5 A4 turns x, y, z only; its row 2 goes onto e_z by A5 A4 in the same way.
  const Mat4d M = multiply(R, transpose(A321));
  Vec4d u = M[2];
  a[3] = zeroing_angle(u, 0, 1);
  u = apply(plane_rotation(0, 1, a[3]), u);
  a[4] = zeroing_angle(u, 1, 2);
  const Mat4d A54 = multiply(plane_rotation(1, 2, a[4]), plane_rotation(0, 1, a[3]));
  // What is left is A6 = Rxy(θ6).
  const Mat4d A6 = multiply(M, transpose(A54));
  a[5] = std::atan2(A6[1][0], A6[0][0]);
  for (double& x : a) x *= kDeg;
  return a;
}

Mat4d turn_screen(const Mat4d& R, int i, int j, double radians) { return multiply(plane_rotation(i, j, radians), R); }

Mat4d plane_view(int k) {
  static constexpr int kPlanes[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};
  const int a = kPlanes[k][0], b = kPlanes[k][1];
  int rest[2], n = 0;
  for (int c = 0; c < 4; ++c)
    if (c != a && c != b) rest[n++] = c;
  const int order[4] = {a, b, rest[0], rest[1]};
  Mat4d P{};
  for (int r = 0; r < 4; ++r) P[r][order[r]] = 1;
  // The permutation's sign: flip the last row of an odd one, so that P is a rotation.
  int inversions = 0;
  for (int x = 0; x < 4; ++x)
    for (int y = x + 1; y < 4; ++y) inversions += order[x] > order[y];
  if (inversions % 2) P[3][order[3]] = -1;
  return P;
}

const char* plane_view_name(int k) {
  static const char* const kNames[6] = {"XY", "XZ", "XW", "YZ", "YW", "ZW"};
  return kNames[k];
}

Angles tidy_angles(const Angles& a) {
  Angles out{};
  for (int k = 0; k < 6; ++k) {
    double x = std::round(a[k] * 1e9) / 1e9;
    if (x <= -180.0) x += 360.0;
    out[k] = x == 0 ? 0.0 : x;
  }
  return out;
}

}  // namespace surf4::viewer
