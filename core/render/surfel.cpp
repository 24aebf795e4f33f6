// The surfel radius estimate: k nearest neighbours in R4 on a Morton-ordered uniform grid, at a
// sixteenth of the points (the sites), which every other point then takes from its nearest site.
// Each search looks at the occupied cells of its 3^4 only as far as their bounding boxes allow
// (a cell that cannot change the result is skipped), 8 points at a time.
#include "core/render/surfel.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <limits>
#include <utility>
#include <vector>

#include "core/render/big_array.h"
#include "core/shade/shading.h"

namespace surf4 {
namespace {

// Neighbours are searched among a quarter of the points: d_k among a fraction f of the points
// is d_k/√f of the full set's, so radius = d_k·√(f/k) with f measured. Four times fewer
// distances, and the estimate averages over a disc of 4k points, which smooths it.
constexpr int kSubsample = 4;
// The estimate itself runs at the sites, a sixteenth of the points (a subset of the candidates);
// every other point takes the estimate of its nearest site. The density and the radius vary on
// the scale of the density kernel (2σ = 6 radii), several site spacings (about 4 point
// spacings), so this loses little, and it costs a sixteenth of the searches.
constexpr int kSiteEvery = 16;
static_assert(kSiteEvery % kSubsample == 0, "the sites are candidates");
// The grid's cells hold this many points on average (16 candidates, 4 sites): a cell's
// neighbourhood (its 3^4 cells) is found once for all of its points, and a cell side is still
// beyond every search radius at the sites (the k-th candidate, 2σ).
constexpr std::size_t kCellPoints = 16;
constexpr uint32_t kNone = ~uint32_t{0};

// The 16 low bits of x moved to every fourth bit.
inline uint64_t spread4(uint64_t x) {
  x &= 0xFFFFu;
  x = (x | (x << 24)) & 0x000000FF000000FFull;
  x = (x | (x << 12)) & 0x000F000F000F000Full;
  x = (x | (x << 6)) & 0x0303030303030303ull;
  x = (x | (x << 3)) & 0x1111111111111111ull;
  return x;
}

inline uint64_t morton4(uint32_t a, uint32_t b, uint32_t c, uint32_t d) {
  return spread4(a) | (spread4(b) << 1) | (spread4(c) << 2) | (spread4(d) << 3);
}

struct Bounds {
  std::array<float, 4> lo{std::numeric_limits<float>::infinity(), std::numeric_limits<float>::infinity(),
                          std::numeric_limits<float>::infinity(), std::numeric_limits<float>::infinity()};
  std::array<float, 4> hi{-std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity(),
                          -std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity()};
  std::size_t finite = 0;
};

// Open addressing: Morton prefix of a cell -> its index among the occupied cells (key and
// value side by side, so that a lookup reads one cache line).
class CellTable {
 public:
  explicit CellTable(std::size_t cells) {
    std::size_t size = 16;
    while (size < 2 * cells) size <<= 1;
    mask_ = size - 1;
    slots_.assign(size, Slot{kEmpty, 0});
  }
  void insert(uint64_t key, uint32_t value) {
    std::size_t h = hash(key);
    while (slots_[h].key != kEmpty) h = (h + 1) & mask_;
    slots_[h] = Slot{key, value};
  }
  // The index of `key`, or -1.
  int64_t find(uint64_t key) const {
    for (std::size_t h = hash(key);; h = (h + 1) & mask_) {
      if (slots_[h].key == key) return slots_[h].value;
      if (slots_[h].key == kEmpty) return -1;
    }
  }

 private:
  static constexpr uint64_t kEmpty = ~uint64_t{0};
  struct Slot {
    uint64_t key;
    uint64_t value;
  };
  std::size_t hash(uint64_t key) const { return static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ull) >> 20) & mask_; }
  std::size_t mask_ = 0;
  std::vector<Slot> slots_;
};

// Whether a point is a site (2), another candidate (1) or neither (0): a hash of its
// coordinates' bits, so the choice does not depend on the order of the points. About a quarter
// of the points are candidates, and a quarter of those are sites.
inline unsigned selection(float x, float y, float z, float w) {
  uint32_t b[4];
  std::memcpy(&b[0], &x, 4), std::memcpy(&b[1], &y, 4), std::memcpy(&b[2], &z, 4), std::memcpy(&b[3], &w, 4);
  uint64_t h = 0x9E3779B97F4A7C15ull;
  for (uint32_t v : b) h = (h ^ v) * 0xBF58476D1CE4E5B9ull, h ^= h >> 29;
  const uint64_t r = h >> 40;
  return r % kSiteEvery == 0 ? 2u : r % kSubsample == 0 ? 1u : 0u;
}

// A point's Morton code and index: sorted by code, ties by index.
struct Keyed {
  uint64_t first;
  uint32_t second;
  bool operator<(const Keyed& o) const { return first < o.first || (first == o.first && second < o.second); }
};

// An axis-aligned box in R4 (empty: lo > hi).
struct CellBox {
  float lo[4] = {std::numeric_limits<float>::infinity(), std::numeric_limits<float>::infinity(),
                 std::numeric_limits<float>::infinity(), std::numeric_limits<float>::infinity()};
  float hi[4] = {-std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity(),
                 -std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity()};
};

// A squared distance below every point-to-point squared distance it bounds, for certain: the
// bound is computed with other roundings than the distances, so it is lowered by far more than
// their rounding error before it is compared.
constexpr float kShrink = 0.999f;

// The points of a cell are searched in runs of this many, each run's distances one vector.
constexpr uint32_t kChunk = 8;

// kChunk floats, one vector (GCC's vector extension: lane by lane the scalar operations, same
// rounding).
using V8 = float __attribute__((vector_size(4 * kChunk)));
constexpr V8 kLanes = {0, 1, 2, 3, 4, 5, 6, 7};
constexpr V8 kFour = {4, 4, 4, 4, 4, 4, 4, 4};

// The offsets p[0..kChunk) − x of one coordinate (through references: a vector argument or
// result would depend on the target's vector ABI).
inline void offsets8(V8& out, const float* p, float x) {
  std::memcpy(&out, p, sizeof out);
  out -= x;
}

// The squared distance from p to the box (0 inside it; infinite for an empty box).
inline float point_gap2(const float p[4], const CellBox& b) {
  float g2 = 0;
  for (int k = 0; k < 4; ++k) {
    const float g = std::max({0.0f, b.lo[k] - p[k], p[k] - b.hi[k]});
    g2 += g * g;
  }
  return g2;
}

// The squared distance between two boxes (0 where they overlap).
inline float box_gap2(const CellBox& a, const CellBox& b) {
  float g2 = 0;
  for (int k = 0; k < 4; ++k) {
    const float g = std::max({0.0f, b.lo[k] - a.hi[k], a.lo[k] - b.hi[k]});
    g2 += g * g;
  }
  return g2;
}

}  // namespace

void estimate_surfel_radii(const SplatPoints& P, float* out, float* weight) {
  float* density = weight;
  const std::size_t n = P.count;
  const float* pl[4] = {P.px.data(), P.py.data(), P.pz.data(), P.pw.data()};
  auto finite = [&](std::size_t i) {
    return std::isfinite(pl[0][i]) && std::isfinite(pl[1][i]) && std::isfinite(pl[2][i]) && std::isfinite(pl[3][i]);
  };
  std::fill(out, out + n, 0.0f);
  if (weight) std::fill(weight, weight + n, 1.0f);
  const Bounds b = tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, n, 1 << 14), Bounds{},
      [&](const tbb::blocked_range<std::size_t>& r, Bounds acc) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) {
          if (!finite(i)) continue;
          ++acc.finite;
          for (int k = 0; k < 4; ++k) acc.lo[k] = std::min(acc.lo[k], pl[k][i]), acc.hi[k] = std::max(acc.hi[k], pl[k][i]);
        }
        return acc;
      },
      [](Bounds x, const Bounds& y) {
        for (int k = 0; k < 4; ++k) x.lo[k] = std::min(x.lo[k], y.lo[k]), x.hi[k] = std::max(x.hi[k], y.hi[k]);
        x.finite += y.finite;
        return x;
      });
  if (b.finite < 2) return;
  double side = 0;
  for (int k = 0; k < 4; ++k) side = std::max(side, double(b.hi[k]) - double(b.lo[k]));
  if (!(side > 0) || !std::isfinite(side)) return;

  // Quantise to 16 bits per axis of the cube [lo, lo + side] and sort by Morton code: a cell of
  // level j (side side/2^j) is then a run of equal code prefixes.
  const double to_q = 65535.0 / side;
  // In blocks: each block's finite points, counted, then written from the block's offset, so
  // that `order` lists them in index order as a serial loop would.
  constexpr std::size_t kBlock = std::size_t{1} << 14;
  const std::size_t blocks = (n + kBlock - 1) / kBlock;
  std::vector<std::size_t> block_at(blocks + 1, 0);
  tbb::parallel_for(std::size_t{0}, blocks, [&](std::size_t bl) {
    std::size_t count = 0;
    for (std::size_t i = bl * kBlock; i < std::min(n, (bl + 1) * kBlock); ++i) count += finite(i);
    block_at[bl + 1] = count;
  });
  for (std::size_t bl = 0; bl < blocks; ++bl) block_at[bl + 1] += block_at[bl];
  // Uninitialised (every element is written below): these arrays are tens of megabytes.
  BigArray<Keyed> order_store(b.finite);
  Keyed* const order = order_store.data();
  tbb::parallel_for(std::size_t{0}, blocks, [&](std::size_t bl) {
    std::size_t at = block_at[bl];
    for (std::size_t i = bl * kBlock; i < std::min(n, (bl + 1) * kBlock); ++i) {
      if (!finite(i)) continue;
      uint32_t q[4];
      for (int k = 0; k < 4; ++k)
        q[k] = static_cast<uint32_t>(std::clamp((double(pl[k][i]) - b.lo[k]) * to_q, 0.0, 65535.0));
      order[at++] = {morton4(q[0], q[1], q[2], q[3]), static_cast<uint32_t>(i)};
    }
  });
  const std::size_t m = b.finite;
  tbb::parallel_sort(order, order + m);

  // The finest level whose occupied cells hold >= kCellPoints points on average. A new cell of
  // level j starts where a code differs from the previous one in its top j nibbles: one pass
  // counts the codes by their first differing nibble.
  using Nibbles = std::array<std::size_t, 16>;
  const Nibbles first_diff = tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(1, std::max<std::size_t>(m, 1), kBlock), Nibbles{},
      [&](const tbb::blocked_range<std::size_t>& r, Nibbles acc) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) {
          const uint64_t x = order[i].first ^ order[i - 1].first;
          if (x) ++acc[static_cast<std::size_t>(63 - std::countl_zero(x)) / 4];
        }
        return acc;
      },
      [](Nibbles x, const Nibbles& y) {
        for (std::size_t k = 0; k < 16; ++k) x[k] += y[k];
        return x;
      });
  int level = 0;
  for (int j = 16; j >= 1; --j) {
    std::size_t cells = 1;
    for (int nib = 16 - j; nib < 16; ++nib) cells += first_diff[static_cast<std::size_t>(nib)];
    if (m >= kCellPoints * cells) {
      level = j;
      break;
    }
  }
  const int shift = 4 * (16 - level), qshift = 16 - level;
  // A code's cell (level 0: the one cell; a shift by 64 would be undefined).
  auto cell_of = [shift](uint64_t code) { return shift >= 64 ? uint64_t{0} : code >> shift; };
  const double h = side / double(1 << level);  // the cell side

  std::vector<uint32_t> cell_begin;  // runs of equal prefix in `order`
  for (std::size_t i = 0; i < m; ++i)
    if (i == 0 || cell_of(order[i].first) != cell_of(order[i - 1].first)) cell_begin.push_back(static_cast<uint32_t>(i));
  const std::size_t cells = cell_begin.size();
  cell_begin.push_back(static_cast<uint32_t>(m));
  // Within each cell, the sites first, then the other candidates, then the rest (each part in
  // the Morton order).
  std::vector<uint32_t> site_end(cells), cand_end(cells);
  const std::size_t total_candidates = tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, cells, 256), std::size_t{0},
      [&](const tbb::blocked_range<std::size_t>& r, std::size_t acc) {
        std::vector<Keyed> cand, rest;
        for (std::size_t c = r.begin(); c != r.end(); ++c) {
          cand.clear(), rest.clear();
          uint32_t at = cell_begin[c];
          for (uint32_t i = cell_begin[c]; i < cell_begin[c + 1]; ++i) {
            const uint32_t p = order[i].second;
            const unsigned kind = selection(pl[0][p], pl[1][p], pl[2][p], pl[3][p]);
            if (kind == 2) order[at++] = order[i];
            else if (kind == 1) cand.push_back(order[i]);
            else rest.push_back(order[i]);
          }
          site_end[c] = at;
          std::copy(cand.begin(), cand.end(), order + at);
          at += static_cast<uint32_t>(cand.size());
          cand_end[c] = at;
          std::copy(rest.begin(), rest.end(), order + at);
          acc += at - cell_begin[c];
        }
        return acc;
      },
      std::plus<>());
  if (total_candidates <= static_cast<std::size_t>(kSurfelNeighbours)) return;
  const float fraction = static_cast<float>(double(total_candidates) / double(m));
  CellTable table(cells);
  for (std::size_t c = 0; c < cells; ++c) table.insert(cell_of(order[cell_begin[c]].first), static_cast<uint32_t>(c));
  // Positions in sorted order, relative to lo (cells' neighbours are then near in memory).
  // kChunk floats past the end of each plane: read by the last run's vector, unused.
  const std::size_t plane = m + kChunk;
  BigArray<float> s_store(4 * plane);
  std::fill(s_store.data(), s_store.data() + 4 * plane, 0.0f);
  float* const s[4] = {s_store.data(), s_store.data() + plane, s_store.data() + 2 * plane, s_store.data() + 3 * plane};
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, m, 1 << 14), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i)
      for (int k = 0; k < 4; ++k) s[k][i] = pl[k][order[i].second] - b.lo[k];
  });
  // Each cell's bounding boxes (in the sorted positions' coordinates) of its sites, its
  // candidates and all its points: a cell whose box lies at least the current k-th distance (or
  // 2σ, or the nearest site so far) away from a point holds nothing that point's search would
  // take, and is skipped.
  std::vector<CellBox> site_box(cells), cand_box(cells), all_box(cells);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cells, 256), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t c = r.begin(); c != r.end(); ++c) {
      CellBox sb, cb, ab;
      for (uint32_t i = cell_begin[c]; i < cell_begin[c + 1]; ++i) {
        CellBox& bx = i < site_end[c] ? sb : i < cand_end[c] ? cb : ab;
        for (int k = 0; k < 4; ++k) bx.lo[k] = std::min(bx.lo[k], s[k][i]), bx.hi[k] = std::max(bx.hi[k], s[k][i]);
      }
      for (int k = 0; k < 4; ++k) {
        cb.lo[k] = std::min(cb.lo[k], sb.lo[k]), cb.hi[k] = std::max(cb.hi[k], sb.hi[k]);
        ab.lo[k] = std::min(ab.lo[k], cb.lo[k]), ab.hi[k] = std::max(ab.hi[k], cb.hi[k]);
      }
      site_box[c] = sb, cand_box[c] = cb, all_box[c] = ab;
    }
  });
  const int top = (1 << level) - 1;
  const float h2 = static_cast<float>(h * h);
  const float inv_sqrt_k = std::sqrt(fraction / static_cast<float>(kSurfelNeighbours));
  const float* const s0 = s[0];
  const float* const s1 = s[1];
  const float* const s2 = s[2];
  const float* const s3 = s[3];

  // The occupied cells among the 3^4 around cell c, in the order of the offsets (the order of the
  // density sum), and the same cells nearest first (the order of the searches).
  struct Near {
    std::vector<uint32_t> cell, by_distance;
    std::vector<float> gap;  // squared distance from c's box to each near cell's box
  };
  auto gather = [&](std::size_t c, Near& nb) {
    // The cell's integer coordinates, from its first point's code.
    const uint64_t code = order[cell_begin[c]].first;
    int q[4];
    for (int k = 0; k < 4; ++k) {
      uint32_t v = 0;
      for (int bit = 0; bit < 16; ++bit) v |= static_cast<uint32_t>((code >> (4 * bit + k)) & 1u) << bit;
      q[k] = static_cast<int>(v >> qshift);
    }
    nb.cell.clear();
    for (int d = 0; d < 81; ++d) {
      int nq[4], rest = d;
      bool ok = true;
      for (int k = 0; k < 4; ++k) {
        nq[k] = q[k] + rest % 3 - 1;
        rest /= 3;
        ok = ok && nq[k] >= 0 && nq[k] <= top;
      }
      if (!ok) continue;
      const int64_t at = table.find(morton4(nq[0], nq[1], nq[2], nq[3]));
      if (at >= 0) nb.cell.push_back(static_cast<uint32_t>(at));
    }
    const std::size_t nn = nb.cell.size();
    nb.gap.resize(nn);
    nb.by_distance.resize(nn);
    for (std::size_t j = 0; j < nn; ++j)
      nb.gap[j] = box_gap2(all_box[c], all_box[nb.cell[j]]), nb.by_distance[j] = static_cast<uint32_t>(j);
    std::sort(nb.by_distance.begin(), nb.by_distance.end(), [&](uint32_t a, uint32_t b) {
      return nb.gap[a] < nb.gap[b] || (nb.gap[a] == nb.gap[b] && a < b);
    });
  };

  // The k-NN radius at sorted point i of a cell with neighbourhood nb.
  auto knn_radius = [&](uint32_t i, const Near& nb) {
    const float x = s0[i], y = s1[i], z = s2[i], w = s3[i];
    const float p[4] = {x, y, z, w};
    float best[kSurfelNeighbours];
    std::fill(best, best + kSurfelNeighbours, h2);
    for (uint32_t jn : nb.by_distance) {
      // Every candidate of this cell, and of the cells after it, is at least this far.
      if (nb.gap[jn] * kShrink >= best[kSurfelNeighbours - 1]) break;
      const uint32_t at = nb.cell[jn];
      if (point_gap2(p, cand_box[at]) * kShrink >= best[kSurfelNeighbours - 1]) continue;
      for (uint32_t jb = cell_begin[at]; jb < cand_end[at]; jb += kChunk) {
        // The squared distances of kChunk candidates as one vector (lanes past the end unused).
        const uint32_t len = std::min(kChunk, cand_end[at] - jb);
        V8 dx, dy, dz, dw;
        offsets8(dx, s0 + jb, x), offsets8(dy, s1 + jb, y), offsets8(dz, s2 + jb, z), offsets8(dw, s3 + jb, w);
        const V8 d2 = ((dx * dx + dy * dy) + dz * dz) + dw * dw;
        unsigned bits = 0;
        for (int t = 0; t < 8; ++t) bits |= (d2[t] < best[kSurfelNeighbours - 1] ? 1u : 0u) << t;
        bits &= (1u << len) - 1u;
        if (i >= jb && i < jb + len) bits &= ~(1u << (i - jb));
        for (; bits; bits &= bits - 1u) {
          const float v = d2[std::countr_zero(bits)];
          if (v >= best[kSurfelNeighbours - 1]) continue;
          int k = kSurfelNeighbours - 1;
          while (k > 0 && best[k - 1] > v) {
            best[k] = best[k - 1];
            --k;
          }
          best[k] = v;
        }
      }
    }
    return std::sqrt(best[kSurfelNeighbours - 1]) * inv_sqrt_k;
  };

  // The density at sorted point i (of a cell with neighbourhood nb) for the radius r.
  auto density_at = [&](uint32_t i, const Near& nb, float radius) {
    const float x = s0[i], y = s1[i], z = s2[i], w = s3[i];
    const float p[4] = {x, y, z, w};
    const float sigma = std::min(kDefaultSurfelScale * radius, 0.5f * static_cast<float>(h));
    const float inv_s2 = sigma > 0 ? 1.0f / (sigma * sigma) : 0.0f;
    // Lane by lane over the runs of each cell, cells in the offsets' order, then the lanes in
    // order: a skipped cell or point would only have added 0.
    V8 acc = {};
    for (std::size_t jn = 0; jn < nb.cell.size(); ++jn) {
      const uint32_t at = nb.cell[jn];
      if (nb.gap[jn] * kShrink * inv_s2 >= 4.0f || point_gap2(p, all_box[at]) * kShrink * inv_s2 >= 4.0f) continue;
      for (uint32_t jb = cell_begin[at]; jb < cell_begin[at + 1]; jb += kChunk) {
        const uint32_t len = std::min(kChunk, cell_begin[at + 1] - jb);
        V8 dx, dy, dz, dw;
        offsets8(dx, s0 + jb, x), offsets8(dy, s1 + jb, y), offsets8(dz, s2 + jb, z), offsets8(dw, s3 + jb, w);
        const V8 qq = (((dx * dx + dy * dy) + dz * dz) + dw * dw) * inv_s2;
        // The footprint's own profile (core/shade/shading.glsl), all lanes at once; the points
        // at 2σ or more, and the lanes past the cell's end, add 0.
        // Clamped to 4, where the profile is exactly 0.
        const V8 kv = shade::surf4_surfel_profile(qq < kFour ? qq : kFour);
        acc += len == kChunk ? kv : (kLanes < static_cast<float>(len) ? kv : V8{});
      }
    }
    float sum = 0;
    for (uint32_t t = 0; t < kChunk; ++t) sum += acc[t];
    return sum;
  };

  // (1) Every cell's neighbourhood, and the radius at its sites.
  std::vector<Near> near(cells);
  std::vector<float> site_sum(cells, 0.0f);  // the sum of each cell's site radii
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cells, 64), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t c = r.begin(); c != r.end(); ++c) {
      gather(c, near[c]);
      float sum = 0;
      for (uint32_t i = cell_begin[c]; i < site_end[c]; ++i) sum += knn_radius(i, near[c]);
      site_sum[c] = sum;
    }
  });
  // (2) Each cell's radius: the mean over its sites, or over the sites of its 3^4 cells where it
  // has none (each point its own k-NN radius where they have none either); then every point's
  // density for that radius.
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cells, 64), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t c = r.begin(); c != r.end(); ++c) {
      const Near& nb = near[c];
      double sum = site_sum[c];
      std::size_t count = site_end[c] - cell_begin[c];
      if (count == 0)
        for (uint32_t at : nb.cell) sum += site_sum[at], count += site_end[at] - cell_begin[at];
      const float cell_radius = count ? static_cast<float>(sum / double(count)) : 0.0f;
      for (uint32_t i = cell_begin[c]; i < cell_begin[c + 1]; ++i) {
        const float radius = count ? cell_radius : knn_radius(i, nb);
        out[order[i].second] = radius;
        if (density) density[order[i].second] = density_at(i, nb, radius);
      }
    }
  });
}

SurfelInputs surfel_inputs(const SplatPoints& P) {
  const std::size_t n = P.count;
  SurfelInputs in;
  in.radius.resize(n);
  in.weight.resize(n);
  estimate_surfel_radii(P, in.radius.data(), in.weight.data());
  // Weights 1/D normalised to a mean of 1. The point itself counts, so D >= the profile's peak
  // (about 1 - e^-2); a D
  // below that (the neighbour search found no cell for a sparse, lattice-like sample, such as
  // preset d at depth 8, whose every weight was 0 and whose image was background) is the point
  // alone.
  const float kSelf = shade::surf4_surfel_profile(0.0f);
  double sum = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const float d = in.weight[i];
    in.weight[i] = 1.0f / (std::isfinite(d) && d >= kSelf ? d : kSelf);
    sum += in.weight[i];
  }
  const double to_mean = sum > 0 ? double(n) / sum : 1.0;
  for (std::size_t i = 0; i < n; ++i) in.weight[i] = static_cast<float>(in.weight[i] * to_mean);
  if (!P.radius.empty()) std::copy(P.radius.data(), P.radius.data() + n, in.radius.begin());
  return in;
}

}  // namespace surf4
