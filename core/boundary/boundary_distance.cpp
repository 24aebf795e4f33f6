// BoundaryDistance from samples: segments per facet in a NearestPointIndex, and parallel,
// exact queries bounded by max_radius that share Embree gathers between nearby points.
#include "core/boundary/boundary_distance.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/util/thread_count.h"

namespace surf4 {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
// The coarse sharing radius, a fraction of the domain diagonal, and the fine group size
// (see run_block). Only speed depends on them, never the result.
constexpr double kCoarseShare = 1.0 / 16;
constexpr int kFineGroup = 64;

// Clips the segment a + s(b - a), s in [0,1], to the box [lo,hi] (dim coordinates, grown by
// a relative hair so that samples exactly on a facet edge stay). False when nothing is left.
bool clip(float* a, float* b, const float* lo, const float* hi, int dim) {
  float s0 = 0.0f, s1 = 1.0f;
  for (int j = 0; j < dim; ++j) {
    const float tol = 1e-5f * (hi[j] - lo[j]);
    const float l = lo[j] - tol, h = hi[j] + tol, d = b[j] - a[j];
    if (d == 0.0f) {
      if (a[j] < l || a[j] > h) return false;
      continue;
    }
    float t0 = (l - a[j]) / d, t1 = (h - a[j]) / d;
    if (t0 > t1) std::swap(t0, t1);
    s0 = std::max(s0, t0);
    s1 = std::min(s1, t1);
    if (s0 > s1) return false;
  }
  float na[3], nb[3];
  for (int j = 0; j < dim; ++j) {
    na[j] = a[j] + s0 * (b[j] - a[j]);
    nb[j] = a[j] + s1 * (b[j] - a[j]);
  }
  for (int j = 0; j < dim; ++j) a[j] = na[j], b[j] = nb[j];
  return true;
}

}  // namespace

BoundaryDistance BoundaryDistance::from_samples(const Box& domain, const std::vector<FacetSamples>& facets, int threads) {
  const int n = domain.dim;
  if (n < 2 || n > 4) throw std::invalid_argument("BoundaryDistance: the domain must have 2 to 4 dimensions");
  if (!domain.valid()) throw std::invalid_argument("BoundaryDistance: invalid domain box");
  BoundaryDistance bd;
  bd.dim_ = n;
  bd.threads_ = clamp_thread_count(threads);
  bd.delta_coarse_ = static_cast<float>(domain.diagonal() * kCoarseShare);
  for (int j = 0; j < n; ++j) {
    bd.box_lo_[j] = static_cast<float>(domain.lo[j]);
    bd.box_scale_[j] = static_cast<float>(65535.0 / (domain.hi[j] - domain.lo[j]));
  }
  std::vector<std::vector<Segment3>> sets;
  for (const FacetSamples& f : facets) {
    if (f.axis < 0 || f.axis >= n) throw std::invalid_argument("BoundaryDistance: facet axis out of range");
    if (f.samples.dim != n) throw std::invalid_argument("BoundaryDistance: facet samples must have the domain's dimension");
    if (f.value != domain.lo[f.axis] && f.value != domain.hi[f.axis])
      throw std::invalid_argument("BoundaryDistance: a facet's value must be the box's lo or hi on its axis");
    Facet fac{f.axis, static_cast<float>(f.value), -1, {-1, -1, -1}};
    float lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
    for (int j = 0, k = 0; j < n; ++j)
      if (j != f.axis) {
        fac.other[k] = j;
        lo[k] = static_cast<float>(domain.lo[j]);
        hi[k] = static_cast<float>(domain.hi[j]);
        ++k;
      }
    const int fd = n - 1;  // the facet's own dimension (<= 3)
    const bool segments = f.samples.tangent_dim >= 1 && f.half_length > 0.0;
    const float h = static_cast<float>(f.half_length);
    std::vector<Segment3> segs;
    segs.reserve(f.samples.size());
    for (std::size_t i = 0; i < f.samples.size(); ++i) {
      const float* p = f.samples.point(i);
      Segment3 s{{0, 0, 0}, {0, 0, 0}};
      for (int k = 0; k < fd; ++k) s.a[k] = s.b[k] = p[fac.other[k]];
      if (segments) {
        const float* t = f.samples.tangent(i, 0);
        for (int k = 0; k < fd; ++k) {
          s.a[k] -= h * t[fac.other[k]];
          s.b[k] += h * t[fac.other[k]];
        }
      }
      bool finite = true;
      for (int k = 0; k < 3; ++k) finite = finite && std::isfinite(s.a[k]) && std::isfinite(s.b[k]);
      // Only what lies in the facet is boundary: S continues outside Ω, ∂S does not.
      if (finite && clip(s.a, s.b, lo, hi, fd)) segs.push_back(s);
    }
    if (segs.empty()) continue;
    bd.sample_count_ += segs.size();
    // Several FacetSamples for one facet share its set (the query keeps one per facet).
    auto same = std::find_if(bd.facets_.begin(), bd.facets_.end(),
                             [&](const Facet& g) { return g.axis == fac.axis && g.value == fac.value; });
    if (same != bd.facets_.end()) {
      auto& set = sets[static_cast<std::size_t>(same->set)];
      set.insert(set.end(), segs.begin(), segs.end());
      continue;
    }
    fac.set = static_cast<int>(sets.size());
    bd.facets_.push_back(fac);
    sets.push_back(std::move(segs));
  }
  for (int j = 0; j < 4; ++j) bd.facet_lo_[j] = -kInf, bd.facet_hi_[j] = kInf;
  for (const Facet& fac : bd.facets_)
    (fac.value == static_cast<float>(domain.lo[fac.axis]) ? bd.facet_lo_ : bd.facet_hi_)[fac.axis] = fac.value;
  // The same segments in R4 (the facet coordinate fixed, n = 3 padded with a zero axis),
  // in the form the exact distance loop reads.
  for (const Facet& fac : bd.facets_) {
    bd.set_offset_.push_back(static_cast<uint32_t>(bd.seg4_.size()));
    for (const Segment3& s : sets[static_cast<std::size_t>(fac.set)]) {
      Seg4 g{};
      g.a[fac.axis] = fac.value;
      for (int k = 0; k < 3; ++k)
        if (fac.other[k] >= 0) {
          g.a[fac.other[k]] = s.a[k];
          g.d[fac.other[k]] = s.b[k] - s.a[k];
        }
      const float dd = g.d[0] * g.d[0] + g.d[1] * g.d[1] + g.d[2] * g.d[2] + g.d[3] * g.d[3];
      g.inv_dd = dd > 0.0f ? 1.0f / dd : 0.0f;
      bd.seg4_.push_back(g);
    }
  }
  bd.index_ = NearestPointIndex(std::move(sets));
  return bd;
}

// ---------------------------------------------------------------------------------------
// Queries. One Embree query per point costs 1-3 µs here (a query ball of radius ~D meets
// many BVH boxes of a curve), i.e. several times the whole budget for 1.5 M points. But the
// points arrive in a spatially coherent order (the sampler's leaf order: the descendants of
// one seed are consecutive, within a couple of leaf diagonals), so the search is shared,
// exactly:
//   The sampled distance D̃(p) = min over all segments is 1-Lipschitz. Take a centre c,
//   any U >= D̃(c) (a real segment's distance), a radius Δ, and
//   G = {segments t : |c − t| <= ρ}, ρ = min(U + 2Δ, R + Δ). For p with |p − c| <= Δ and
//   D̃(p) < R, p's nearest segment t has |c − t| <= D̃(p) + Δ <= min(D̃(c) + 2Δ, R + Δ) <= ρ,
//   so t ∈ G and min over G is D̃(p) exactly (and >= R when D̃(p) >= R).
// Two levels: an Embree gather G_B around a coarse reference C (radius Δ_B, rare), then
// for each group of up to kFineGroup consecutive points within Δ_B of C, a fine set
// G_s ⊂ G_B by the same rule around the group's centroid (Δ = the group's own spread),
// filtered by brute force: G_B holds every segment G_s needs. Each point then scans only
// G_s. Every output is the same min-over-segments loop, so the bits do not depend on which
// group or reference a point got: any thread count and block split give the same result.

namespace {

// Gathered segments, in groups of kLanes: each group holds 9 rows of kLanes floats (a.x,
// a.y, a.z, a.w, d.x, .., d.w, 1/|d|²), so the distance loop runs over fixed-width groups that
// the compiler turns into SIMD code (16 lanes: one AVX-512 or two AVX2 registers per row;
// measured ~25 % faster than 8 here despite more padding). The last group is padded with
// segments far away (never nearest).
constexpr int kLanes = 16;
constexpr int kGroup = 9 * kLanes;
constexpr int kMaxGroup = 64;  // the most points min_squared_distances takes at once
static_assert(kFineGroup <= kMaxGroup);
constexpr float kFar = 1e30f;  // its squared distance overflows to +inf: never a minimum

struct Gathered {
  std::vector<float> buf;
  std::size_t count = 0;  // real segments
  std::size_t size() const { return count; }
  std::size_t groups() const { return buf.size() / kGroup; }
  const float* group(std::size_t g) const { return buf.data() + g * kGroup; }
  void clear() {
    buf.clear();
    count = 0;
  }
  void push(const float* a, const float* d, float inv) {
    const std::size_t lane = count % kLanes;
    if (lane == 0) buf.resize(buf.size() + kGroup);
    float* g = buf.data() + (count / kLanes) * kGroup;
    for (int j = 0; j < 4; ++j) g[j * kLanes + lane] = a[j], g[(4 + j) * kLanes + lane] = d[j];
    g[8 * kLanes + lane] = inv;
    ++count;
  }
  void pad() {
    if (count % kLanes == 0) return;
    float* g = buf.data() + (count / kLanes) * kGroup;
    for (std::size_t lane = count % kLanes; lane < kLanes; ++lane) {
      for (int j = 0; j < 4; ++j) g[j * kLanes + lane] = kFar, g[(4 + j) * kLanes + lane] = 0.0f;
      g[8 * kLanes + lane] = 0.0f;
    }
  }
};

// Squared distances from p to the kLanes segments of a group: e[l] receives each (when
// e is not null) and best[l] the least so far. This is the one formula every output value
// comes from; one flat loop over the lanes, so that it vectorises.
inline void lane_squared_distances(const float* g, const float* p, float* best, float* e) {
  const float *ax = g, *ay = g + kLanes, *az = g + 2 * kLanes, *aw = g + 3 * kLanes;
  const float *dx = g + 4 * kLanes, *dy = g + 5 * kLanes, *dz = g + 6 * kLanes, *dw = g + 7 * kLanes;
  const float* inv = g + 8 * kLanes;
  const float px = p[0], py = p[1], pz = p[2], pw = p[3];
  for (int l = 0; l < kLanes; ++l) {
    const float vx = px - ax[l], vy = py - ay[l], vz = pz - az[l], vw = pw - aw[l];
    float t = (vx * dx[l] + vy * dy[l] + vz * dz[l] + vw * dw[l]) * inv[l];
    t = t < 0.0f ? 0.0f : t;
    t = t > 1.0f ? 1.0f : t;
    const float ex = vx - t * dx[l], ey = vy - t * dy[l], ez = vz - t * dz[l], ew = vw - t * dw[l];
    const float d2 = ex * ex + ey * ey + ez * ez + ew * ew;
    if (e) e[l] = d2;
    best[l] = d2 < best[l] ? d2 : best[l];
  }
}

float lane_min(const float* best) {
  float v = kInf;
  for (int l = 0; l < kLanes; ++l) v = best[l] < v ? best[l] : v;
  return v;
}

// min over G of the squared distance from p to each segment; with `e`, also every distance.
float min_squared_distance(const Gathered& g, const float* p, float* e = nullptr) {
  alignas(64) float best[kLanes];
  for (int l = 0; l < kLanes; ++l) best[l] = kInf;
  for (std::size_t k = 0; k < g.groups(); ++k) lane_squared_distances(g.group(k), p, best, e ? e + k * kLanes : nullptr);
  return lane_min(best);
}

// For each of m points p[q]: out[q] = min over G of the squared distance from p[q]. The
// segment group is the outer loop, so its nine vectors are loaded once for all m points.
void min_squared_distances(const Gathered& g, const float (*p)[4], int m, float* out) {
  alignas(64) float best[kMaxGroup][kLanes];
  for (int q = 0; q < m; ++q)
    for (int l = 0; l < kLanes; ++l) best[q][l] = kInf;
  for (std::size_t k = 0; k < g.groups(); ++k) {
    const float* grp = g.group(k);
    for (int q = 0; q < m; ++q) lane_squared_distances(grp, p[q], best[q], nullptr);
  }
  for (int q = 0; q < m; ++q) out[q] = lane_min(best[q]);
}

// out = the segments of `in` whose squared distance e (from min_squared_distance) is <= rho2.
void select(const Gathered& in, const float* e, float rho2, Gathered& out) {
  out.clear();
  for (std::size_t k = 0; k < in.size(); ++k)
    if (e[k] <= rho2) {
      const float* g = in.group(k / kLanes);
      const std::size_t lane = k % kLanes;
      const float a[4] = {g[lane], g[kLanes + lane], g[2 * kLanes + lane], g[3 * kLanes + lane]};
      const float d[4] = {g[4 * kLanes + lane], g[5 * kLanes + lane], g[6 * kLanes + lane], g[7 * kLanes + lane]};
      out.push(a, d, g[8 * kLanes + lane]);
    }
  out.pad();
}

}  // namespace

struct BoundaryDistance::Workspace {
  Gathered coarse, fine;
  std::vector<uint32_t> found;
  std::vector<float> e;
};

float BoundaryDistance::nearest_squared(const float* p, float d2) const {
  const int nf = static_cast<int>(facets_.size());
  float off2[8];
  int order[8];
  for (int f = 0; f < nf; ++f) {
    const float d = p[facets_[f].axis] - facets_[f].value;
    off2[f] = d * d;
    order[f] = f;
  }
  for (int i = 1; i < nf; ++i)  // insertion sort: at most 8 facets
    for (int j = i; j > 0 && off2[order[j]] < off2[order[j - 1]]; --j) std::swap(order[j], order[j - 1]);
  // Nearest facets first: a facet whose offset alone exceeds the best cannot improve it.
  for (int oi = 0; oi < nf; ++oi) {
    const int f = order[oi];
    if (!(off2[f] < d2)) break;
    const Facet& fac = facets_[f];
    float q[3];
    for (int k = 0; k < 3; ++k) q[k] = fac.other[k] >= 0 ? p[fac.other[k]] : 0.0f;
    NearestPointIndex::Nearest nb{d2 - off2[f], 0};
    if (index_.nearest(fac.set, q, nb)) d2 = std::min(d2, off2[f] + nb.d2);
  }
  return d2;
}

void BoundaryDistance::gather(const float* p, float rho2, Workspace& ws) const {
  ws.coarse.clear();
  for (std::size_t f = 0; f < facets_.size(); ++f) {
    const Facet& fac = facets_[f];
    const float off = p[fac.axis] - fac.value;
    if (!(off * off <= rho2)) continue;
    float q[3];
    for (int k = 0; k < 3; ++k) q[k] = fac.other[k] >= 0 ? p[fac.other[k]] : 0.0f;
    ws.found.clear();
    index_.gather(fac.set, q, rho2 - off * off, ws.found);
    for (uint32_t i : ws.found) {
      const Seg4& s = seg4_[set_offset_[f] + i];
      ws.coarse.push(s.a, s.d, s.inv_dd);
    }
  }
  ws.coarse.pad();
}

// Points order[begin..end) (or begin..end without an order) into out, sharing gathers
// between nearby points (see above).
void BoundaryDistance::run_block(const PointSet& points, const uint32_t* order, std::size_t begin, std::size_t end,
                                 float r, float* out, Workspace& ws) const {
  const float r2 = r * r;
  const float dB = delta_coarse_, dB2 = dB * dB;
  // Radii get a relative hair of slack: Embree's and the filters' float arithmetic differ
  // from the output loop's by rounding.
  constexpr float kSlack = 1.0f + 0x1p-14f;
  auto dist2 = [](const float* a, const float* b) {
    return (a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]) +
           (a[3] - b[3]) * (a[3] - b[3]);
  };
  float C[4] = {0, 0, 0, 0};
  bool have_coarse = false;
  // The pending fine group: up to kFineGroup consecutive (unculled) points, all within Δ_B
  // of C, so G_B holds each one's nearest segment. Around their centroid c (Δ = the largest
  // distance from c to a member; c itself may lie anywhere) U = min over G_B at c is a real
  // segment's distance, hence >= D̃(c), which is all the rule needs.
  float pos[kFineGroup][4];
  std::size_t idx[kFineGroup];
  int m = 0;
  auto flush = [&] {
    if (m == 0) return;
    float c[4] = {0, 0, 0, 0};
    for (int k = 0; k < m; ++k)
      for (int j = 0; j < 4; ++j) c[j] += pos[k][j];
    for (int j = 0; j < 4; ++j) c[j] /= static_cast<float>(m);
    float spread2 = 0.0f;
    for (int k = 0; k < m; ++k) spread2 = std::max(spread2, dist2(pos[k], c));
    const float delta = std::sqrt(spread2) * kSlack;
    ws.e.resize(ws.coarse.groups() * kLanes);
    const float u2 = min_squared_distance(ws.coarse, c, ws.e.data());  // a real segment's: >= D̃(c)
    const float rho = std::min(std::sqrt(u2) + 2.0f * delta, r + delta) * kSlack;
    select(ws.coarse, ws.e.data(), rho * rho, ws.fine);
    float d2[kFineGroup];
    min_squared_distances(ws.fine, pos, m, d2);
    for (int k = 0; k < m; ++k) out[idx[k]] = d2[k] < r2 ? std::sqrt(d2[k]) : r;
    m = 0;
  };
  const int n = dim_;
  for (std::size_t k = begin; k < end; ++k) {
    const std::size_t i = order ? order[k] : k;
    float p[4] = {0, 0, 0, 0};
    const float* src = points.point(i);
    bool finite = true;
    for (int j = 0; j < n; ++j) p[j] = src[j], finite = finite && std::isfinite(src[j]);
    if (!finite) {  // no distance; and it must not join (and spoil) a group
      out[i] = std::numeric_limits<float>::quiet_NaN();
      continue;
    }
    // A facet's offset bounds the distance to its samples from below: far from every
    // facet that has boundary, the answer is "at least r" at once. (Facets without
    // boundary sit at ±inf, so this is a fixed 8-term min.)
    float min_off2 = kInf;
    for (int j = 0; j < 4; ++j) {
      const float a = p[j] - facet_lo_[j], b = p[j] - facet_hi_[j];
      min_off2 = std::min(min_off2, std::min(a * a, b * b));
    }
    if (min_off2 >= r2) {
      out[i] = r;
      continue;
    }
    if (!have_coarse || dist2(p, C) > dB2) {
      flush();  // the pending group belongs to the old coarse set
      // New coarse reference at p: U = D̃(p) (capped) from an Embree search, its radius
      // seeded by the last fine set (any real segment's distance bounds D̃(p) from above).
      float u2 = (r + dB) * (r + dB);
      if (ws.fine.size()) u2 = std::min(u2, min_squared_distance(ws.fine, p));
      u2 = nearest_squared(p, u2 * kSlack);
      const float rho = std::min(std::sqrt(u2) + 2.0f * dB, r + dB) * kSlack;
      gather(p, rho * rho, ws);
      std::copy(p, p + 4, C);
      have_coarse = true;
    }
    std::copy(p, p + 4, pos[m]);
    idx[m++] = i;
    if (m == kFineGroup) flush();
  }
  flush();
}

double BoundaryDistance::distance(const float* p, double max_radius) const {
  if (!(max_radius >= 0.0)) throw std::invalid_argument("BoundaryDistance: max_radius must be >= 0");
  if (facets_.empty()) return max_radius;  // (no dimension to read p with)
  PointSet one;
  one.dim = dim_;
  one.tangent_dim = 0;
  one.data.assign(p, p + dim_);
  float out;
  distances(one, max_radius, &out);
  return out;
}

// Whether consecutive points are mostly close (as the sampler's leaf order makes them):
// judged on up to 4096 pairs spread over the set.
bool BoundaryDistance::coherent(const PointSet& points) const {
  const std::size_t count = points.size();
  if (count < 2) return true;
  const std::size_t pairs = std::min<std::size_t>(4096, count - 1), step = (count - 1) / pairs;
  const float far2 = 0.25f * delta_coarse_ * delta_coarse_;
  std::size_t jumps = 0;
  for (std::size_t k = 0; k < pairs; ++k) {
    const float *a = points.point(k * step), *b = points.point(k * step + 1);
    float d2 = 0.0f;
    for (int j = 0; j < points.dim; ++j) d2 += (a[j] - b[j]) * (a[j] - b[j]);
    jumps += !(d2 <= far2);
  }
  return jumps * 8 < pairs;  // fewer than 1 in 8 steps longer than Δ_B / 2
}

// A permutation of the points along a Morton (Z-order) curve over the domain box, 16 bits
// per axis: neighbours on the curve are near in space, which is all the queries need.
std::vector<uint32_t> BoundaryDistance::morton_order(const PointSet& points, float r2) const {
  const std::size_t count = points.size();
  if (count > std::numeric_limits<uint32_t>::max()) return {};  // (keep the given order)
  struct Key {
    uint64_t code;
    uint32_t index;
  };
  std::vector<Key> keys(count);
  auto spread = [](uint64_t v) {  // 16 bits -> every 4th bit of 64
    v &= 0xffffull;
    v = (v | (v << 24)) & 0x000000ff000000ffull;
    v = (v | (v << 12)) & 0x000f000f000f000full;
    v = (v | (v << 6)) & 0x0303030303030303ull;
    v = (v | (v << 3)) & 0x1111111111111111ull;
    return v;
  };
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, count, 16384), [&](const tbb::blocked_range<std::size_t>& range) {
    for (std::size_t i = range.begin(); i < range.end(); ++i) {
      const float* p = points.point(i);
      uint64_t code = 0;
      float min_off2 = kInf;
      for (int j = 0; j < dim_; ++j) {
        const float t = (p[j] - box_lo_[j]) * box_scale_[j];
        const float c = t > 0.0f ? (t < 65535.0f ? t : 65535.0f) : 0.0f;  // NaN -> 0
        code |= spread(static_cast<uint64_t>(c)) << j;
        const float a = p[j] - facet_lo_[j], b = p[j] - facet_hi_[j];
        min_off2 = std::min(min_off2, std::min(a * a, b * b));
      }
      // Points the facet offsets answer at once need no order: they go last, unsorted.
      keys[i] = {min_off2 >= r2 ? ~0ull : code, static_cast<uint32_t>(i)};
    }
  });
  const auto last = std::partition(keys.begin(), keys.end(), [](const Key& k) { return k.code != ~0ull; });
  tbb::parallel_sort(keys.begin(), last, [](const Key& a, const Key& b) {
    return a.code < b.code || (a.code == b.code && a.index < b.index);
  });
  std::vector<uint32_t> order(count);
  for (std::size_t i = 0; i < count; ++i) order[i] = keys[i].index;
  return order;
}

void BoundaryDistance::distances(const PointSet& points, double max_radius, float* out) const {
  run_distances(points, nullptr, max_radius, out);
}

void BoundaryDistance::distances(const PointSet& points, std::span<const uint32_t> only, double max_radius,
                                 float* out) const {
  const std::size_t count = points.size();
  for (std::size_t j = 0; j < only.size(); ++j)
    if (only[j] >= count || (j > 0 && only[j] <= only[j - 1]))
      throw std::invalid_argument("BoundaryDistance: the points to take must be increasing indices of the points");
  run_distances(points, &only, max_radius, out);
}

void BoundaryDistance::run_distances(const PointSet& points, const std::span<const uint32_t>* only, double max_radius,
                                     float* out) const {
  if (points.dim != dim_ && !facets_.empty())
    throw std::invalid_argument("BoundaryDistance: points of dimension " + std::to_string(points.dim) +
                                ", boundary of dimension " + std::to_string(dim_));
  if (!(max_radius >= 0.0)) throw std::invalid_argument("BoundaryDistance: max_radius must be >= 0");
  const std::size_t count = points.size();
  const float r = static_cast<float>(max_radius);
  if (facets_.empty()) {
    auto one = [&](std::size_t i) {
      bool finite = true;
      for (int j = 0; j < points.dim; ++j) finite = finite && std::isfinite(points.point(i)[j]);
      out[i] = finite ? r : std::numeric_limits<float>::quiet_NaN();
    };
    if (only)
      for (const uint32_t i : *only) one(i);
    else
      for (std::size_t i = 0; i < count; ++i) one(i);
    return;
  }
  auto run = [&] {
    // An incoherent order would make nearly every point a coarse reference (~3 µs each):
    // visit the points along a Morton curve instead. The answers do not depend on it.
    std::vector<uint32_t> order;
    const uint32_t* ord = only ? only->data() : nullptr;
    std::size_t queries = only ? only->size() : count;
    if (!coherent(points)) {
      order = morton_order(points, r * r);
      if (only && !order.empty()) {  // the Morton order of the points asked for
        std::vector<uint8_t> wanted(count, 0);
        for (const uint32_t i : *only) wanted[i] = 1;
        order.erase(std::remove_if(order.begin(), order.end(), [&](uint32_t i) { return !wanted[i]; }), order.end());
      }
      if (!order.empty()) ord = order.data(), queries = order.size();
    }
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, queries, 4096), [&](const tbb::blocked_range<std::size_t>& range) {
      Workspace ws;
      run_block(points, ord, range.begin(), range.end(), r, out, ws);
    });
  };
  if (threads_ > 0) {
    tbb::task_arena arena(threads_);
    arena.execute(run);
  } else {
    run();
  }
}

}  // namespace surf4
