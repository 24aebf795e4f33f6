// Transposing a PointSet (12 floats per point, AoS) into the splatter's planes, in parallel.
#include "core/render/splat_points.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace surf4 {
namespace {

// Gram–Schmidt: v1 = a/|a|, v2 = the part of b orthogonal to v1, normalised; zeros when the
// frame is degenerate or not finite. Two reciprocals instead of eight divisions, and no
// branches, so the loop over points vectorises (the stores go to 12 separate planes).
inline void orthonormal_frame(const float* a, const float* b, double* v1, double* v2) {
  double na2 = 0.0, nb2_in = 0.0;
  for (int k = 0; k < 4; ++k) na2 += double(a[k]) * a[k], nb2_in += double(b[k]) * b[k];
  const double na = std::sqrt(na2);
  const double inv_a = na > 1e-30 ? 1.0 / na : 0.0;
  double ab = 0.0;
  for (int k = 0; k < 4; ++k) {
    v1[k] = a[k] * inv_a;
    ab += v1[k] * b[k];
  }
  double nb2 = 0.0;
  for (int k = 0; k < 4; ++k) {
    v2[k] = b[k] - ab * v1[k];
    nb2 += v2[k] * v2[k];
  }
  const double nb = std::sqrt(nb2);
  const bool ok = std::isfinite(na) && std::isfinite(nb) && na > 1e-30 && nb > 1e-6 * std::sqrt(nb2_in);
  const double inv_b = ok ? 1.0 / nb : 0.0, keep_a = ok ? 1.0 : 0.0;
  for (int k = 0; k < 4; ++k) {
    v2[k] *= inv_b;
    v1[k] *= keep_a;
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
  if (!points.radius.empty() && points.radius.size() != n)
    throw std::invalid_argument("surfel radii: one per point expected");
  static std::atomic<uint64_t> next_id{1};
  SplatPoints s;
  s.count = n;
  s.id = next_id++;
  BigArray<float>* planes[12] = {&s.px, &s.py, &s.pz, &s.pw, &s.ax, &s.ay, &s.az, &s.aw, &s.bx, &s.by, &s.bz, &s.bw};
  for (auto* p : planes) p->allocate(n);
  s.t.allocate(n);
  s.d.allocate(n);
  const float none = std::numeric_limits<float>::infinity();
  float* __restrict pl[12];
  for (int k = 0; k < 12; ++k) pl[k] = planes[k]->data();
  float* __restrict tp = s.t.data();
  float* __restrict dp = s.d.data();
  const float* __restrict src0 = points.data.data();
  const float* tr = transfer.empty() ? nullptr : transfer.data();
  const float* dr = distance.empty() ? nullptr : distance.data();
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1 << 14), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      const float* src = src0 + 12 * i;
      double v1[4], v2[4];
      orthonormal_frame(src + 4, src + 8, v1, v2);
      for (int k = 0; k < 4; ++k) {
        pl[k][i] = src[k];
        pl[4 + k][i] = static_cast<float>(v1[k]);
        pl[8 + k][i] = static_cast<float>(v2[k]);
      }
      const float t = tr ? tr[i] : 0.0f;
      tp[i] = std::isnan(t) ? -std::numeric_limits<float>::infinity() : t;
      dp[i] = dr ? dr[i] : none;
    }
  });
  if (!points.radius.empty()) {
    s.radius.allocate(n);
    std::copy(points.radius.begin(), points.radius.end(), s.radius.data());
  }
  return s;
}

}  // namespace surf4
