// Transposing a PointSet (12 floats per point, AoS) into the splatter's planes, in parallel.
#include "core/render/splat_points.h"

#include <tbb/blocked_range.h>
#include <sys/mman.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <vector>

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

std::atomic<uint64_t> next_id{1};

}  // namespace

uint64_t next_splat_points_id() { return next_id++; }

SplatPoints make_splat_points(const PointSet& points, std::span<const float> transfer,
                              std::span<const float> distance, const Box* keep_inside, PointSet* consume) {
  if (points.dim != 4 || points.tangent_dim != 2)
    throw std::invalid_argument("the renderer needs points in R4 with two tangent vectors each");
  const std::size_t n = points.size();
  if (!transfer.empty() && transfer.size() != n)
    throw std::invalid_argument("transfer values: one per point expected");
  if (!distance.empty() && distance.size() != n)
    throw std::invalid_argument("boundary distances: one per point expected");
  if (!points.radius.empty() && points.radius.size() != n)
    throw std::invalid_argument("surfel radii: one per point expected");
  if (keep_inside && keep_inside->dim != 4) throw std::invalid_argument("the clip box must be 4-dimensional");
  if (consume && consume != &points) throw std::invalid_argument("make_splat_points consumes only the points it reads");
  const float* __restrict src0 = points.data.data();
  // The kept points: all of them, or those inside keep_inside, counted per block of points so
  // that each block writes its own range of the planes in the points' order.
  constexpr std::size_t kBlock = std::size_t{1} << 14;
  const std::size_t blocks = (n + kBlock - 1) / kBlock;
  std::vector<std::size_t> block_at(blocks + 1, 0);
  float lo[4] = {}, hi[4] = {};
  if (keep_inside)
    for (int k = 0; k < 4; ++k) lo[k] = static_cast<float>(keep_inside->lo[k]), hi[k] = static_cast<float>(keep_inside->hi[k]);
  auto kept = [&](std::size_t i) {  // with keep_inside only
    const float* p = src0 + 12 * i;
    bool in = true;
    // Rounded to float as the points are: a point on the boundary stays in.
    for (int k = 0; k < 4; ++k) in = in && p[k] >= lo[k] && p[k] <= hi[k];
    return in;
  };
  if (keep_inside) {
    tbb::parallel_for(std::size_t{0}, blocks, [&](std::size_t b) {
      std::size_t c = 0;
      for (std::size_t i = b * kBlock; i < std::min(n, (b + 1) * kBlock); ++i) c += kept(i);
      block_at[b + 1] = c;
    });
  } else {
    for (std::size_t b = 0; b < blocks; ++b) block_at[b + 1] = std::min(n, (b + 1) * kBlock) - b * kBlock;
  }
  for (std::size_t b = 0; b < blocks; ++b) block_at[b + 1] += block_at[b];
  const std::size_t m = block_at[blocks];

  SplatPoints s;
  s.count = m;
  s.id = next_splat_points_id();
  BigArray<float>* planes[12] = {&s.px, &s.py, &s.pz, &s.pw, &s.ax, &s.ay, &s.az, &s.aw, &s.bx, &s.by, &s.bz, &s.bw};
  for (auto* p : planes) p->allocate(m);
  s.t.allocate(m);
  s.d.allocate(m);
  if (!points.radius.empty()) s.radius.allocate(m);
  const float none = std::numeric_limits<float>::infinity();
  float* __restrict pl[12];
  for (int k = 0; k < 12; ++k) pl[k] = planes[k]->data();
  float* __restrict tp = s.t.data();
  float* __restrict dp = s.d.data();
  float* __restrict rp = points.radius.empty() ? nullptr : s.radius.data();
  const float* tr = transfer.empty() ? nullptr : transfer.data();
  const float* dr = distance.empty() ? nullptr : distance.data();
  const float* rr = points.radius.empty() ? nullptr : points.radius.data();
  // Point i into plane slot j.
  auto put = [&](std::size_t i, std::size_t j) {
    const float* src = src0 + 12 * i;
    double v1[4], v2[4];
    orthonormal_frame(src + 4, src + 8, v1, v2);
    for (int k = 0; k < 4; ++k) {
      pl[k][j] = src[k];
      pl[4 + k][j] = static_cast<float>(v1[k]);
      pl[8 + k][j] = static_cast<float>(v2[k]);
    }
    const float t = tr ? tr[i] : 0.0f;
    tp[j] = std::isnan(t) ? -std::numeric_limits<float>::infinity() : t;
    dp[j] = dr ? dr[i] : none;
  };
  auto fill = [&](std::size_t b) {
    const std::size_t end = std::min(n, (b + 1) * kBlock);
    if (!keep_inside) {
      for (std::size_t i = b * kBlock; i < end; ++i) put(i, i);  // no branch: vectorises
      if (rp) std::copy(rr + b * kBlock, rr + end, rp + b * kBlock);
      return;
    }
    std::size_t j = block_at[b];
    for (std::size_t i = b * kBlock; i < end; ++i) {
      if (!kept(i)) continue;
      put(i, j);
      if (rp) rp[j] = rr[i];
      ++j;
    }
  };
  if (!consume) {
    tbb::parallel_for(std::size_t{0}, blocks, fill);
    return s;
  }
  // Slab by slab (the blocks of one slab in parallel), each slab's whole huge pages of the point
  // records released once it is read: the records are read in order, so what lies before the
  // slab's end is done with.
  constexpr std::size_t kSlab = 8;  // blocks per slab: 6 MB of records
  constexpr std::uintptr_t kPage = std::uintptr_t{2} << 20;
  const auto base = reinterpret_cast<std::uintptr_t>(src0);
  std::uintptr_t released = (base + kPage - 1) / kPage * kPage;  // the first whole page
  for (std::size_t b0 = 0; b0 < blocks; b0 += kSlab) {
    const std::size_t b1 = std::min(blocks, b0 + kSlab);
    tbb::parallel_for(b0, b1, fill);
    const std::uintptr_t done = (base + 12 * sizeof(float) * std::min(n, b1 * kBlock)) / kPage * kPage;
    if (done > released) {
      madvise(reinterpret_cast<void*>(released), done - released, MADV_DONTNEED);
      released = done;
    }
  }
  *consume = PointSet{};
  return s;
}

}  // namespace surf4
