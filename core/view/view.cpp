// Euler-angle rotations and fit-to-image for the 4-D view (docs/DESIGN.md §5). Everything here is in
// double; the shading stage receives the resolved rows and scales rounded once to float.
#include "core/view/view.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace surf4 {

Mat4d identity4() {
  Mat4d m{};
  for (int i = 0; i < 4; ++i) m[i][i] = 1.0;
  return m;
}

Mat4d multiply(const Mat4d& a, const Mat4d& b) {
  Mat4d m{};
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      double s = 0.0;
      for (int k = 0; k < 4; ++k) s += a[i][k] * b[k][j];
      m[i][j] = s;
    }
  return m;
}

Mat4d plane_rotation(int i, int j, double radians) {
  Mat4d m = identity4();
  const double c = std::cos(radians), s = std::sin(radians);
  m[i][i] = c;
  m[j][j] = c;
  m[i][j] = -s;
  m[j][i] = s;
  return m;
}

Mat4d view_rotation(const std::array<double, 6>& degrees) {
  constexpr double kDeg = std::numbers::pi / 180.0;
  constexpr int X = 0, Y = 1, Z = 2, W = 3;
  // Applied to a vector right to left: θ1 first. Written as the product of docs/DESIGN.md §5,
  // left to right.
  const Mat4d factors[6] = {
      plane_rotation(X, Y, degrees[5] * kDeg), plane_rotation(Y, Z, degrees[4] * kDeg),
      plane_rotation(X, Y, degrees[3] * kDeg), plane_rotation(Z, W, degrees[2] * kDeg),
      plane_rotation(Y, Z, degrees[1] * kDeg), plane_rotation(X, Y, degrees[0] * kDeg),
  };
  Mat4d r = factors[0];
  for (int k = 1; k < 6; ++k) r = multiply(r, factors[k]);
  return r;
}

std::array<double, 2> View::project(const Vec4d& p) const {
  double x = 0.0, y = 0.0;
  for (int k = 0; k < 4; ++k) {
    x += rotation[0][k] * (p[k] - center[k]);
    y += rotation[1][k] * (p[k] - center[k]);
  }
  return {scale * x, scale * y};
}

std::array<double, 2> View::ndc_scale() const {
  // Square pixels: the shorter image side spans [-kScreenHalfExtent, kScreenHalfExtent].
  const double shorter = std::min(width, height);
  return {shorter / width / kScreenHalfExtent, shorter / height / kScreenHalfExtent};
}

namespace {

struct Bounds {
  double lo[2] = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  double hi[2] = {-std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
  void join(const Bounds& o) {
    for (int a = 0; a < 2; ++a) lo[a] = std::min(lo[a], o.lo[a]), hi[a] = std::max(hi[a], o.hi[a]);
  }
};

// Bounding box of (⟨m1, p⟩, ⟨m2, p⟩) over the points with finite coordinates.
Bounds projected_bounds(const Mat4d& r, const PointSet& points) {
  const std::size_t n = points.size();
  return tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, n, 1 << 14), Bounds{},
      [&](const tbb::blocked_range<std::size_t>& range, Bounds b) {
        for (std::size_t i = range.begin(); i != range.end(); ++i) {
          const float* p = points.point(i);
          double s[2] = {0.0, 0.0};
          for (int a = 0; a < 2; ++a)
            for (int k = 0; k < 4; ++k) s[a] += r[a][k] * p[k];
          if (!std::isfinite(s[0]) || !std::isfinite(s[1])) continue;
          for (int a = 0; a < 2; ++a) b.lo[a] = std::min(b.lo[a], s[a]), b.hi[a] = std::max(b.hi[a], s[a]);
        }
        return b;
      },
      [](Bounds a, const Bounds& b) {
        a.join(b);
        return a;
      });
}

}  // namespace

View resolve_view(const ViewSpec& spec, const PointSet* points) {
  View v;
  v.rotation = view_rotation(spec.angles_deg);
  v.angles_deg = spec.angles_deg;
  v.width = spec.width;
  v.height = spec.height;
  v.scale = spec.scale;
  v.center = spec.center;
  if (!spec.fit || points == nullptr || points->empty() || points->dim != 4) return v;

  const Bounds b = projected_bounds(v.rotation, *points);
  if (!(b.lo[0] <= b.hi[0]) || !(b.lo[1] <= b.hi[1])) return v;
  const double mid[2] = {0.5 * (b.lo[0] + b.hi[0]), 0.5 * (b.lo[1] + b.hi[1])};
  const double half[2] = {0.5 * (b.hi[0] - b.lo[0]), 0.5 * (b.hi[1] - b.lo[1])};
  for (int k = 0; k < 4; ++k) v.center[k] = mid[0] * v.rotation[0][k] + mid[1] * v.rotation[1][k];
  // γ·half·ndc_scale = kFitMargin on the tighter axis (ndc_scale is taken at γ = 1).
  v.scale = 1.0;
  const std::array<double, 2> ns = v.ndc_scale();
  double gamma = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 2; ++a)
    if (half[a] > 0.0) gamma = std::min(gamma, kFitMargin / (half[a] * ns[a]));
  v.scale = std::isfinite(gamma) ? gamma : 1.0;
  return v;
}

}  // namespace surf4
