// Transposing a PointSet (12 floats per point, AoS) into the splatter's planes, in parallel.
#include "raster/splat_points.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace surf4 {
namespace {

// Gram–Schmidt: v1 = a/|a|, v2 = the part of b orthogonal to v1, normalised; zeros when the
// frame is degenerate or not finite.
void orthonormal_frame(const float* a, const float* b, double* v1, double* v2) {
  double na = 0.0;
  for (int k = 0; k < 4; ++k) na += double(a[k]) * a[k];
  na = std::sqrt(na);
  double ab = 0.0;
  for (int k = 0; k < 4; ++k) {
    v1[k] = na > 1e-30 ? a[k] / na : 0.0;
    ab += v1[k] * b[k];
  }
  double nb = 0.0;
  for (int k = 0; k < 4; ++k) {
    v2[k] = b[k] - ab * v1[k];
    nb += v2[k] * v2[k];
  }
  nb = std::sqrt(nb);
  double norm_b = 0.0;
  for (int k = 0; k < 4; ++k) norm_b += double(b[k]) * b[k];
  const bool ok = std::isfinite(na) && std::isfinite(nb) && na > 1e-30 && nb > 1e-6 * std::sqrt(norm_b);
  for (int k = 0; k < 4; ++k) {
    v2[k] = ok ? v2[k] / nb : 0.0;
    v1[k] = ok ? v1[k] : 0.0;
  }
}

}  // namespace

SplatPoints make_splat_points(const PointSet& points, std::span<const float> transfer,
                              std::span<const float> distance) {
  if (points.dim != 4 || points.tangent_dim != 2)
    throw std::invalid_argument("the renderer needs points in R4 with two tangent vectors each");
  const std::size_t n = points.size();
  if (!transfer.empty() && transfer.size() != n)
    throw std::invalid_argument("transfer values: one per point expected");
  if (!distance.empty() && distance.size() != n)
    throw std::invalid_argument("boundary distances: one per point expected");
  static std::atomic<uint64_t> next_id{1};
  SplatPoints s;
  s.count = n;
  s.id = next_id++;
  BigArray<float>* planes[12] = {&s.px, &s.py, &s.pz, &s.pw, &s.ax, &s.ay, &s.az, &s.aw, &s.bx, &s.by, &s.bz, &s.bw};
  for (auto* p : planes) p->allocate(n);
  s.t.allocate(n);
  s.d.allocate(n);
  const float none = std::numeric_limits<float>::infinity();
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1 << 14), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      const float* src = points.point(i);
      for (int k = 0; k < 4; ++k) (*planes[k])[i] = src[k];
      double v1[4], v2[4];
      orthonormal_frame(src + 4, src + 8, v1, v2);
      for (int k = 0; k < 4; ++k) {
        (*planes[4 + k])[i] = static_cast<float>(v1[k]);
        (*planes[8 + k])[i] = static_cast<float>(v2[k]);
      }
      const float t = transfer.empty() ? 0.0f : transfer[i];
      s.t[i] = std::isnan(t) ? -std::numeric_limits<float>::infinity() : t;
      s.d[i] = distance.empty() ? none : distance[i];
    }
  });
  return s;
}

}  // namespace surf4
