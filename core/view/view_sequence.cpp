// fit_sequence: the 4-D bounding box centre, then for every frame the largest screen-axis
// extent from it, in one parallel pass over the points.
#include "core/view/view_sequence.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace surf4 {
namespace {

bool finite4(const float* p) {
  return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]) && std::isfinite(p[3]);
}

}  // namespace

View sequence_view(const EulerAngles& angles, int width, int height, const SequenceFit& fit) {
  ViewSpec spec;
  spec.angles_deg = angles;
  spec.fit = false;
  spec.scale = fit.scale;
  spec.center = fit.center;
  spec.width = width;
  spec.height = height;
  return resolve_view(spec);
}

SequenceFit fit_sequence(const std::vector<EulerAngles>& frames, int width, int height, const PointSet& points) {
  SequenceFit fit;
  if (frames.empty() || points.empty() || points.dim != 4) return fit;
  const std::size_t n = points.size();
  constexpr double kInf = std::numeric_limits<double>::infinity();

  using Box4 = std::array<double, 8>;  // lo[4], hi[4]
  const Box4 box = tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, n, 1 << 14), Box4{kInf, kInf, kInf, kInf, -kInf, -kInf, -kInf, -kInf},
      [&](const tbb::blocked_range<std::size_t>& r, Box4 b) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) {
          const float* p = points.point(i);
          if (!finite4(p)) continue;
          for (int k = 0; k < 4; ++k) b[k] = std::min(b[k], double(p[k])), b[4 + k] = std::max(b[4 + k], double(p[k]));
        }
        return b;
      },
      [](Box4 a, const Box4& b) {
        for (int k = 0; k < 4; ++k) a[k] = std::min(a[k], b[k]), a[4 + k] = std::max(a[4 + k], b[4 + k]);
        return a;
      });
  if (!(box[0] <= box[4])) return fit;  // no finite point
  for (int k = 0; k < 4; ++k) fit.center[k] = 0.5 * (box[k] + box[4 + k]);

  // Screen rows of every frame, then per frame and axis the largest |⟨m, p − c⟩|.
  const std::size_t f = frames.size();
  std::vector<double> rows(f * 8);
  for (std::size_t j = 0; j < f; ++j) {
    const Mat4d r = view_rotation(frames[j]);
    for (int a = 0; a < 2; ++a)
      for (int k = 0; k < 4; ++k) rows[8 * j + 4 * a + k] = r[a][k];
  }
  const Vec4d c = fit.center;
  const std::vector<double> extent = tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, n, 1 << 12), std::vector<double>(2 * f, 0.0),
      [&](const tbb::blocked_range<std::size_t>& r, std::vector<double> e) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) {
          const float* p = points.point(i);
          if (!finite4(p)) continue;
          const double d[4] = {p[0] - c[0], p[1] - c[1], p[2] - c[2], p[3] - c[3]};
          for (std::size_t j = 0; j < 2 * f; ++j) {
            const double* m = &rows[4 * j];
            e[j] = std::max(e[j], std::abs(m[0] * d[0] + m[1] * d[1] + m[2] * d[2] + m[3] * d[3]));
          }
        }
        return e;
      },
      [](std::vector<double> a, const std::vector<double>& b) {
        for (std::size_t j = 0; j < a.size(); ++j) a[j] = std::max(a[j], b[j]);
        return a;
      });

  // As resolve_view: γ·extent·ndc_scale = kFitMargin on the tightest axis of the tightest frame.
  View unit;
  unit.width = width;
  unit.height = height;
  const std::array<double, 2> ns = unit.ndc_scale();
  double gamma = kInf;
  for (std::size_t j = 0; j < f; ++j)
    for (int a = 0; a < 2; ++a)
      if (extent[2 * j + a] > 0.0) gamma = std::min(gamma, kFitMargin / (extent[2 * j + a] * ns[a]));
  fit.scale = std::isfinite(gamma) ? gamma : 1.0;
  return fit;
}

}  // namespace surf4
