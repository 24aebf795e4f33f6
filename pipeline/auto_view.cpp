// choose_auto_view: a coarse search over a Halton set of angle sextuples, then coordinate
// refinement with halving steps, all on a subsample binned into a coarse grid.
#include "pipeline/auto_view.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "core/view/view.h"

namespace surf4 {
namespace {

double radical_inverse(int base, int i) {
  double inv = 1.0 / base, f = inv, r = 0;
  for (; i > 0; i /= base, f *= inv) r += f * (i % base);
  return r;
}

constexpr int kPrimes[6] = {2, 3, 5, 7, 11, 13};
constexpr int kCoarseViews = 48;

}  // namespace

double projected_area(const PointSet& points, const std::array<double, 6>& angles, std::size_t step, int cells) {
  const std::size_t n = points.size();
  if (n == 0 || points.dim != 4 || cells < 1) return 0;
  const Mat4d r = view_rotation(angles);
  std::vector<std::array<double, 2>> xy;
  xy.reserve(n / step + 1);
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  double area_sum = 0;
  for (std::size_t i = 0; i < n; i += step) {
    const float* p = points.point(i);
    double x = 0, y = 0;
    for (int k = 0; k < 4; ++k) x += r[0][k] * p[k], y += r[1][k] * p[k];
    if (!std::isfinite(x) || !std::isfinite(y)) continue;
    if (points.tangent_dim == 2) {
      // |det| of the screen rows on the tangent frame: the point's area element on the screen.
      const float* t1 = points.tangent(i, 0);
      const float* t2 = points.tangent(i, 1);
      double a11 = 0, a12 = 0, a21 = 0, a22 = 0;
      for (int k = 0; k < 4; ++k) a11 += r[0][k] * t1[k], a12 += r[0][k] * t2[k], a21 += r[1][k] * t1[k], a22 += r[1][k] * t2[k];
      if (std::isfinite(a11 * a22 - a12 * a21)) area_sum += std::abs(a11 * a22 - a12 * a21);
    }
    xy.push_back({x, y});
    x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
  }
  const double side = std::max(x1 - x0, y1 - y0);
  if (xy.empty() || !(side > 0)) return 0;
  // The square of the fitted image, centred on the projections' bounding box.
  const double cx = 0.5 * (x0 + x1) - 0.5 * side, cy = 0.5 * (y0 + y1) - 0.5 * side;
  std::vector<unsigned char> hit(static_cast<std::size_t>(cells) * static_cast<std::size_t>(cells), 0);
  std::size_t covered = 0;
  for (const auto& [x, y] : xy) {
    const int i = std::clamp(static_cast<int>((x - cx) / side * cells), 0, cells - 1);
    const int j = std::clamp(static_cast<int>((y - cy) / side * cells), 0, cells - 1);
    unsigned char& h = hit[static_cast<std::size_t>(j) * static_cast<std::size_t>(cells) + static_cast<std::size_t>(i)];
    covered += h == 0;
    h = 1;
  }
  const double coverage = static_cast<double>(covered) / static_cast<double>(hit.size());
  return points.tangent_dim == 2 ? coverage * area_sum / static_cast<double>(xy.size()) : coverage;
}

AutoView choose_auto_view(const PointSet& points, std::size_t max_points) {
  AutoView v;
  const std::size_t n = points.size();
  if (n == 0 || points.dim != 4) return v;
  const std::size_t step = std::max<std::size_t>(1, n / std::max<std::size_t>(1, max_points));
  const std::size_t used = (n + step - 1) / step;
  // About four points a cell where the surface is seen face-on.
  const int cells = std::clamp(static_cast<int>(std::sqrt(static_cast<double>(used) / 4.0)), 4, 64);
  auto area = [&](const std::array<double, 6>& a) {
    ++v.views;
    return projected_area(points, a, step, cells);
  };
  v.area_at_zero = area(v.angles);
  std::array<double, 6> best{};
  double best_area = v.area_at_zero;
  for (int i = 1; i <= kCoarseViews; ++i) {
    std::array<double, 6> a{};
    for (int k = 0; k < 6; ++k) a[k] = std::round(180.0 * radical_inverse(kPrimes[k], i));
    if (const double s = area(a); s > best_area) best_area = s, best = a;
  }
  for (double step_deg = 16; step_deg >= 2; step_deg /= 2) {
    bool moved = true;
    while (moved) {
      moved = false;
      for (int k = 0; k < 6; ++k)
        for (const double d : {step_deg, -step_deg}) {
          std::array<double, 6> a = best;
          a[k] = std::fmod(a[k] + d + 360.0, 360.0);
          if (const double s = area(a); s > best_area + 1e-12) best_area = s, best = a, moved = true;
        }
    }
  }
  if (best_area > v.area_at_zero * 1.02) v.angles = best, v.area = best_area;
  else v.area = v.area_at_zero;
  return v;
}

}  // namespace surf4
