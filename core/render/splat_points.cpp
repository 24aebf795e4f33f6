// Transposing a PointSet (12 floats per point, AoS) into the splatter's planes, in parallel.
#include "core/render/splat_points.h"

#include <tbb/blocked_range.h>
#include <sys/mman.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <vector>

namespace surf4 {
namespace {

// Gram–Schmidt of L frames at once, lane l of each array being frame l: v1 = a/|a|, v2 = the
// part of b orthogonal to v1, normalised; zeros when the frame is degenerate or not finite. Two
// reciprocals instead of eight divisions, no branches, and each step a loop over the lanes, so
// that the lanes vectorise (L = 8) or a loop over points does (L = 1).
template <int L>
inline void orthonormal_frames(const double (&a)[4][L], const double (&b)[4][L], double (&v1)[4][L], double (&v2)[4][L]) {
  double na[L] = {}, nb2_in[L] = {}, ab[L] = {}, nb2[L] = {}, inv_a[L];
  for (int k = 0; k < 4; ++k)
    for (int l = 0; l < L; ++l) na[l] += a[k][l] * a[k][l], nb2_in[l] += b[k][l] * b[k][l];
  for (int l = 0; l < L; ++l) {
    na[l] = std::sqrt(na[l]);
    inv_a[l] = na[l] > 1e-30 ? 1.0 / na[l] : 0.0;
  }
  for (int k = 0; k < 4; ++k)
    for (int l = 0; l < L; ++l) v1[k][l] = a[k][l] * inv_a[l], ab[l] += v1[k][l] * b[k][l];
  for (int k = 0; k < 4; ++k)
    for (int l = 0; l < L; ++l) v2[k][l] = b[k][l] - ab[l] * v1[k][l], nb2[l] += v2[k][l] * v2[k][l];
  for (int l = 0; l < L; ++l) {
    const double nb = std::sqrt(nb2[l]);
    const bool ok = std::isfinite(na[l]) && std::isfinite(nb) && na[l] > 1e-30 && nb > 1e-6 * std::sqrt(nb2_in[l]);
    const double inv_b = ok ? 1.0 / nb : 0.0, keep_a = ok ? 1.0 : 0.0;
    for (int k = 0; k < 4; ++k) v2[k][l] *= inv_b, v1[k][l] *= keep_a;
  }
}

// One frame, from the record's two tangent vectors.
inline void orthonormal_frame(const float* a, const float* b, double* v1, double* v2) {
  double A[4][1], B[4][1], V1[4][1], V2[4][1];
  for (int k = 0; k < 4; ++k) A[k][0] = a[k], B[k][0] = b[k];
  orthonormal_frames<1>(A, B, V1, V2);
  for (int k = 0; k < 4; ++k) v1[k] = V1[k][0], v2[k] = V2[k][0];
}

std::atomic<uint64_t> next_id{1};

constexpr std::size_t kBlock = std::size_t{1} << 14;

// Whether record i lies inside [lo, hi] (rounded to float as the points are: a point on the
// boundary stays in; NaN is not inside).
inline bool inside_box(const float* rec0, std::size_t i, const float lo[4], const float hi[4]) {
  const float* p = rec0 + 12 * i;
  bool in = true;
  for (int k = 0; k < 4; ++k) in = in && p[k] >= lo[k] && p[k] <= hi[k];
  return in;
}

// Where each block of kBlock points starts among the kept ones: all of them, or those inside
// `keep_inside` (lo, hi filled from it), counted per block in parallel.
std::vector<std::size_t> kept_offsets(const PointSet& points, const Box* keep_inside, float lo[4], float hi[4]) {
  const std::size_t n = points.size();
  const std::size_t blocks = (n + kBlock - 1) / kBlock;
  std::vector<std::size_t> block_at(blocks + 1, 0);
  if (keep_inside) {
    for (int k = 0; k < 4; ++k) lo[k] = static_cast<float>(keep_inside->lo[k]), hi[k] = static_cast<float>(keep_inside->hi[k]);
    const float* rec0 = points.data.data();
    tbb::parallel_for(std::size_t{0}, blocks, [&](std::size_t b) {
      std::size_t c = 0;
      for (std::size_t i = b * kBlock; i < std::min(n, (b + 1) * kBlock); ++i) c += inside_box(rec0, i, lo, hi);
      block_at[b + 1] = c;
    });
  } else {
    for (std::size_t b = 0; b < blocks; ++b) block_at[b + 1] = std::min(n, (b + 1) * kBlock) - b * kBlock;
  }
  for (std::size_t b = 0; b < blocks; ++b) block_at[b + 1] += block_at[b];
  return block_at;
}

void check_inputs(const PointSet& points, std::span<const float> transfer, std::span<const float> distance,
                  const Box* keep_inside, PointSet* consume) {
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
}

// Writes point i of the records into plane slot j: the position, the orthonormalised frame, t
// (NaN as -inf) and D (none: infinite), with no branch (so a loop of it vectorises); radius()
// the radius where the points have radii.
struct PlaneWriter {
  const float* src0;
  float* pl[12];
  float *tp, *dp, *rp;
  const float *tr, *dr, *rr;
  void operator()(std::size_t i, std::size_t j) const {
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
    dp[j] = dr ? dr[i] : std::numeric_limits<float>::infinity();
  }
  void radius(std::size_t i, std::size_t j) const {
    if (rp) rp[j] = rr[i];
  }
  // Points idx[0..n) (n <= kLanes) into slots j, j + 1, ...: the records gathered into lanes,
  // their frames orthonormalised together (orthonormal_frames: the same operations as one
  // frame's, so the same bits), then the planes written.
  static constexpr int kLanes = 8;
  void lanes(const uint32_t* idx, std::size_t j, int n) const {
    double a[4][kLanes] = {}, b[4][kLanes] = {};
    float pos[4][kLanes] = {}, t[kLanes] = {}, d[kLanes] = {};
    for (int l = 0; l < n; ++l) {
      const float* src = src0 + 12 * std::size_t{idx[l]};
      for (int k = 0; k < 4; ++k) pos[k][l] = src[k], a[k][l] = src[4 + k], b[k][l] = src[8 + k];
      t[l] = tr ? tr[idx[l]] : 0.0f;
      d[l] = dr ? dr[idx[l]] : std::numeric_limits<float>::infinity();
    }
    double v1[4][kLanes], v2[4][kLanes];
    orthonormal_frames<kLanes>(a, b, v1, v2);
    for (int k = 0; k < 4; ++k)
      for (int l = 0; l < n; ++l) {
        pl[k][j + l] = pos[k][l];
        pl[4 + k][j + l] = static_cast<float>(v1[k][l]);
        pl[8 + k][j + l] = static_cast<float>(v2[k][l]);
      }
    for (int l = 0; l < n; ++l) {
      tp[j + l] = std::isnan(t[l]) ? -std::numeric_limits<float>::infinity() : t[l];
      dp[j + l] = d[l];
      if (rp) rp[j + l] = rr[idx[l]];
    }
  }
};

// `s`'s planes for m points, and the writer that fills them.
PlaneWriter planes_for(SplatPoints& s, std::size_t m, const PointSet& points, std::span<const float> transfer,
                       std::span<const float> distance) {
  s.count = m;
  s.id = next_id++;
  BigArray<float>* planes[12] = {&s.px, &s.py, &s.pz, &s.pw, &s.ax, &s.ay, &s.az, &s.aw, &s.bx, &s.by, &s.bz, &s.bw};
  PlaneWriter w{};
  for (int k = 0; k < 12; ++k) planes[k]->allocate(m), w.pl[k] = planes[k]->data();
  s.t.allocate(m);
  s.d.allocate(m);
  if (!points.radius.empty()) s.radius.allocate(m);
  w.src0 = points.data.data();
  w.tp = s.t.data(), w.dp = s.d.data(), w.rp = points.radius.empty() ? nullptr : s.radius.data();
  w.tr = transfer.empty() ? nullptr : transfer.data();
  w.dr = distance.empty() ? nullptr : distance.data();
  w.rr = points.radius.empty() ? nullptr : points.radius.data();
  return w;
}

// fill(b) for every block b in [0, blocks), in parallel; with `consume`, the point set is
// emptied afterwards (its block goes back to the store, core/geom/bulk_allocator.h). With
// `release_as_read` too, slab by slab (the blocks of one slab in parallel), each slab's whole
// huge pages of the point records released once it is read (records_read(b1): the records
// blocks [0, b1) have read, all of them before that index): the records are read in order, so
// what lies before is done with, and planes as large as the records are never resident with
// them. Without it the records' pages stay faulted in, for the next arrays to reuse.
template <typename Fill, typename RecordsRead>
void fill_blocks(std::size_t blocks, const Fill& fill, const float* src0, PointSet* consume, bool release_as_read,
                 const RecordsRead& records_read) {
  if (!consume || !release_as_read) {
    tbb::parallel_for(std::size_t{0}, blocks, fill);
    if (consume) *consume = PointSet{};
    return;
  }
  constexpr std::size_t kSlab = 8;  // blocks per slab: 6 MB of records
  constexpr std::uintptr_t kPage = std::uintptr_t{2} << 20;
  const auto base = reinterpret_cast<std::uintptr_t>(src0);
  std::uintptr_t released = (base + kPage - 1) / kPage * kPage;  // the first whole page
  for (std::size_t b0 = 0; b0 < blocks; b0 += kSlab) {
    const std::size_t b1 = std::min(blocks, b0 + kSlab);
    tbb::parallel_for(b0, b1, fill);
    const std::uintptr_t done = (base + 12 * sizeof(float) * records_read(b1)) / kPage * kPage;
    if (done > released) {
      madvise(reinterpret_cast<void*>(released), done - released, MADV_DONTNEED);
      released = done;
    }
  }
  *consume = PointSet{};
}

}  // namespace

uint64_t next_splat_points_id() { return next_id++; }

FiniteBounds finite_bounds(const SplatPoints& P) {
  const std::size_t n = P.count;
  const float* const pl[4] = {P.px.data(), P.py.data(), P.pz.data(), P.pw.data()};
  using V8 = float __attribute__((vector_size(32)));
  using I8 = int __attribute__((vector_size(32)));
  struct Box8 {
    V8 lo[4], hi[4];
    I8 count;  // minus the finite points, per lane (a true comparison is -1)
  };
  constexpr float kInf = std::numeric_limits<float>::infinity();
  Box8 none{};
  for (int k = 0; k < 4; ++k) none.lo[k] = V8{} + kInf, none.hi[k] = V8{} - kInf;
  const Box8 b = tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, (n + 7) / 8, kBlock / 8), none,
      [&](const tbb::blocked_range<std::size_t>& r, Box8 acc) {
        for (std::size_t c = r.begin(); c != r.end(); ++c) {
          const std::size_t i = 8 * c;
          V8 v[4];
          if (i + 8 <= n) {
            for (int k = 0; k < 4; ++k) std::memcpy(&v[k], pl[k] + i, sizeof v[k]);
          } else {
            for (int k = 0; k < 4; ++k) {
              v[k] = V8{} + std::numeric_limits<float>::quiet_NaN();
              for (std::size_t t = 0; i + t < n; ++t) v[k][t] = pl[k][i + t];
            }
          }
          // A lane is finite when x − x is 0 on every axis (NaN for a NaN or an infinity).
          auto fin = (v[0] - v[0]) == 0;
          for (int k = 1; k < 4; ++k) fin &= (v[k] - v[k]) == 0;
          acc.count += fin;
          for (int k = 0; k < 4; ++k) {
            acc.lo[k] = fin && v[k] < acc.lo[k] ? v[k] : acc.lo[k];
            acc.hi[k] = fin && v[k] > acc.hi[k] ? v[k] : acc.hi[k];
          }
        }
        return acc;
      },
      [](Box8 a, const Box8& o) {
        for (int k = 0; k < 4; ++k) {
          a.lo[k] = o.lo[k] < a.lo[k] ? o.lo[k] : a.lo[k];
          a.hi[k] = o.hi[k] > a.hi[k] ? o.hi[k] : a.hi[k];
        }
        a.count += o.count;
        return a;
      });
  FiniteBounds out;
  for (int k = 0; k < 4; ++k) {
    out.lo[k] = kInf, out.hi[k] = -kInf;
    for (int t = 0; t < 8; ++t) out.lo[k] = std::min(out.lo[k], b.lo[k][t]), out.hi[k] = std::max(out.hi[k], b.hi[k][t]);
  }
  for (int t = 0; t < 8; ++t) out.finite += static_cast<std::size_t>(-static_cast<long long>(b.count[t]));
  return out;
}

SplatPoints make_splat_points(const PointSet& points, std::span<const float> transfer,
                              std::span<const float> distance, const Box* keep_inside, PointSet* consume) {
  check_inputs(points, transfer, distance, keep_inside, consume);
  const std::size_t n = points.size();
  const float* __restrict src0 = points.data.data();
  // The kept points: all of them, or those inside keep_inside, counted per block of points so
  // that each block writes its own range of the planes in the points' order.
  const std::size_t blocks = (n + kBlock - 1) / kBlock;
  float lo[4] = {}, hi[4] = {};
  const std::vector<std::size_t> block_at = kept_offsets(points, keep_inside, lo, hi);
  SplatPoints s;
  const PlaneWriter put = planes_for(s, block_at[blocks], points, transfer, distance);
  auto fill = [&](std::size_t b) {
    const std::size_t end = std::min(n, (b + 1) * kBlock);
    if (!keep_inside) {
      for (std::size_t i = b * kBlock; i < end; ++i) put(i, i);  // no branch: vectorises
      if (put.rp) std::copy(put.rr + b * kBlock, put.rr + end, put.rp + b * kBlock);
      return;
    }
    std::size_t j = block_at[b];
    for (std::size_t i = b * kBlock; i < end; ++i)
      if (inside_box(src0, i, lo, hi)) put(i, j), put.radius(i, j), ++j;
  };
  fill_blocks(blocks, fill, src0, consume, true, [&](std::size_t b1) { return std::min(n, b1 * kBlock); });
  return s;
}

SplatPoints make_splat_points(const PointSet& points, std::span<const float> transfer, std::span<const float> distance,
                              std::span<const uint32_t> only, PointSet* consume) {
  check_inputs(points, transfer, distance, nullptr, consume);
  const std::size_t n = points.size(), m = only.size();
  for (std::size_t j = 0; j < m; ++j)
    if (only[j] >= n || (j > 0 && only[j] <= only[j - 1]))
      throw std::invalid_argument("make_splat_points: the points to take must be increasing indices of the points");
  SplatPoints s;
  const PlaneWriter put = planes_for(s, m, points, transfer, distance);
  const std::size_t blocks = (m + kBlock - 1) / kBlock;
  auto fill = [&](std::size_t b) {
    const std::size_t end = std::min(m, (b + 1) * kBlock);
    for (std::size_t j = b * kBlock; j < end; j += PlaneWriter::kLanes)
      put.lanes(only.data() + j, j, static_cast<int>(std::min<std::size_t>(PlaneWriter::kLanes, end - j)));
  };
  // The records' pages are not released as they are read: the planes of a subset are smaller
  // than the records, and a surfel frame's arrays, made next, reuse the faulted pages (a
  // one-shot render of preset a faults 84 MB fewer fresh pages; bench/RESULTS.md).
  fill_blocks(blocks, fill, points.data.data(), consume, false, [&](std::size_t b1) {
    const std::size_t j = std::min(m, b1 * kBlock);
    return j == 0 ? std::size_t{0} : std::size_t{only[j - 1]} + 1;
  });
  return s;
}

SplatPoints make_position_planes(const PointSet& points, const Box* keep_inside, BulkVector<uint32_t>* source) {
  check_inputs(points, {}, {}, keep_inside, nullptr);
  const std::size_t n = points.size();
  const float* src0 = points.data.data();
  const std::size_t blocks = (n + kBlock - 1) / kBlock;
  float lo[4] = {}, hi[4] = {};
  const std::vector<std::size_t> block_at = kept_offsets(points, keep_inside, lo, hi);
  const std::size_t m = block_at[blocks];
  SplatPoints s;
  s.count = m;
  s.id = next_id++;
  BigArray<float>* planes[4] = {&s.px, &s.py, &s.pz, &s.pw};
  for (auto* p : planes) p->allocate(m);
  if (!points.radius.empty()) s.radius.allocate(m);
  if (source) source->resize(m);
  tbb::parallel_for(std::size_t{0}, blocks, [&](std::size_t b) {
    std::size_t j = block_at[b];
    for (std::size_t i = b * kBlock; i < std::min(n, (b + 1) * kBlock); ++i) {
      if (keep_inside && !inside_box(src0, i, lo, hi)) continue;
      for (int k = 0; k < 4; ++k) (*planes[k])[j] = src0[12 * i + k];
      if (!points.radius.empty()) s.radius[j] = points.radius[i];
      if (source) (*source)[j] = static_cast<uint32_t>(i);
      ++j;
    }
  });
  return s;
}

}  // namespace surf4
