// The surfel radius estimate: k nearest neighbours in R4 on a Morton-ordered uniform grid. Each
// point looks at the occupied cells of its 3^4 only as far as their bounding boxes allow (a cell
// that cannot change the k-th distance or add to the density sum is skipped), 8 points at a time.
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

namespace surf4 {
namespace {

// Neighbours are searched among a quarter of the points: d_k among a fraction f of the points
// is d_k/√f of the full set's, so radius = d_k·√(f/k) with f measured. Four times fewer
// distances, and the estimate averages over a disc of 4k points, which smooths it.
constexpr int kSubsample = 4;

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

// Whether a point is one of the candidates (about a quarter of the points): a hash of its
// coordinates' bits, so the choice does not depend on the order of the points.
inline bool candidate(float x, float y, float z, float w) {
  uint32_t b[4];
  std::memcpy(&b[0], &x, 4), std::memcpy(&b[1], &y, 4), std::memcpy(&b[2], &z, 4), std::memcpy(&b[3], &w, 4);
  uint64_t h = 0x9E3779B97F4A7C15ull;
  for (uint32_t v : b) h = (h ^ v) * 0xBF58476D1CE4E5B9ull, h ^= h >> 29;
  return (h >> 40) % kSubsample == 0;
}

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
  std::vector<std::pair<uint64_t, uint32_t>> order(b.finite);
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
  tbb::parallel_sort(order.begin(), order.end());
  const std::size_t m = order.size();

  // The finest level whose occupied cells hold >= 4 candidates on average. A new cell of level j
  // starts where a code differs from the previous one in its top j nibbles: one pass counts the
  // codes by their first differing nibble.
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
    if (m >= 4 * kSubsample * cells) {
      level = j;
      break;
    }
  }
  const int shift = 4 * (16 - level), qshift = 16 - level;
  const double h = side / double(1 << level);  // the cell side

  std::vector<uint32_t> cell_begin;  // runs of equal prefix in `order`
  for (std::size_t i = 0; i < m; ++i)
    if (i == 0 || (order[i].first >> shift) != (order[i - 1].first >> shift)) cell_begin.push_back(static_cast<uint32_t>(i));
  const std::size_t cells = cell_begin.size();
  cell_begin.push_back(static_cast<uint32_t>(m));
  // Within each cell, the candidates first (stable: the order stays the Morton order).
  std::vector<uint32_t> cand_end(cells);
  const std::size_t total_candidates = tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, cells, 256), std::size_t{0},
      [&](const tbb::blocked_range<std::size_t>& r, std::size_t acc) {
        std::vector<std::pair<uint64_t, uint32_t>> rest;
        for (std::size_t c = r.begin(); c != r.end(); ++c) {
          rest.clear();
          uint32_t at = cell_begin[c];
          for (uint32_t i = cell_begin[c]; i < cell_begin[c + 1]; ++i) {
            const uint32_t p = order[i].second;
            if (candidate(pl[0][p], pl[1][p], pl[2][p], pl[3][p])) order[at++] = order[i];
            else rest.push_back(order[i]);
          }
          cand_end[c] = at;
          acc += at - cell_begin[c];
          std::copy(rest.begin(), rest.end(), order.begin() + at);
        }
        return acc;
      },
      std::plus<>());
  if (total_candidates <= static_cast<std::size_t>(kSurfelNeighbours)) return;
  const float fraction = static_cast<float>(double(total_candidates) / double(m));
  CellTable table(cells);
  for (std::size_t c = 0; c < cells; ++c) table.insert(order[cell_begin[c]].first >> shift, static_cast<uint32_t>(c));
  // Positions in sorted order, relative to lo (cells' neighbours are then near in memory).
  std::vector<float> s[4];
  for (int k = 0; k < 4; ++k) s[k].resize(m + kChunk);  // past the end: read by the last run's vector, unused
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, m, 1 << 14), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i)
      for (int k = 0; k < 4; ++k) s[k][i] = pl[k][order[i].second] - b.lo[k];
  });
  // Each cell's bounding boxes (in the sorted positions' coordinates) of its candidates and of
  // all its points: a cell whose box lies at least the current k-th distance (or 2σ) away from a
  // point holds nothing that point's search would take, and is skipped.
  std::vector<CellBox> cand_box(cells), all_box(cells);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cells, 256), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t c = r.begin(); c != r.end(); ++c) {
      CellBox cb, ab;
      for (uint32_t i = cell_begin[c]; i < cell_begin[c + 1]; ++i) {
        CellBox& bx = i < cand_end[c] ? cb : ab;
        for (int k = 0; k < 4; ++k) bx.lo[k] = std::min(bx.lo[k], s[k][i]), bx.hi[k] = std::max(bx.hi[k], s[k][i]);
      }
      for (int k = 0; k < 4; ++k) ab.lo[k] = std::min(ab.lo[k], cb.lo[k]), ab.hi[k] = std::max(ab.hi[k], cb.hi[k]);
      cand_box[c] = cb, all_box[c] = ab;
    }
  });
  const int top = (1 << level) - 1;
  const float h2 = static_cast<float>(h * h);
  const float inv_sqrt_k = std::sqrt(fraction / static_cast<float>(kSurfelNeighbours));
  const float* const s0 = s[0].data();
  const float* const s1 = s[1].data();
  const float* const s2 = s[2].data();
  const float* const s3 = s[3].data();
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cells, 64), [&](const tbb::blocked_range<std::size_t>& r) {
    // The occupied cells among the 3^4 around a cell, in the order of the offsets (the order of
    // the density sum), and the same cells nearest first (the order of the k-NN search).
    std::vector<uint32_t> near, by_distance;
    std::vector<float> cell_gap;  // squared distance from the cell's box to each near cell's box
    for (std::size_t c = r.begin(); c != r.end(); ++c) {
      // The cell's integer coordinates, from its first point's code.
      const uint64_t code = order[cell_begin[c]].first;
      int q[4];
      for (int k = 0; k < 4; ++k) {
        uint32_t v = 0;
        for (int bit = 0; bit < 16; ++bit) v |= static_cast<uint32_t>((code >> (4 * bit + k)) & 1u) << bit;
        q[k] = static_cast<int>(v >> qshift);
      }
      near.clear();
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
        if (at >= 0) near.push_back(static_cast<uint32_t>(at));
      }
      const std::size_t nn = near.size();
      cell_gap.resize(nn);
      by_distance.resize(nn);
      for (std::size_t j = 0; j < nn; ++j) cell_gap[j] = box_gap2(all_box[c], all_box[near[j]]), by_distance[j] = static_cast<uint32_t>(j);
      std::sort(by_distance.begin(), by_distance.end(), [&](uint32_t a, uint32_t b) {
        return cell_gap[a] < cell_gap[b] || (cell_gap[a] == cell_gap[b] && a < b);
      });
      for (uint32_t i = cell_begin[c]; i < cell_begin[c + 1]; ++i) {
        const float x = s0[i], y = s1[i], z = s2[i], w = s3[i];
        const float p[4] = {x, y, z, w};
        float best[kSurfelNeighbours];
        std::fill(best, best + kSurfelNeighbours, h2);
        for (uint32_t jn : by_distance) {
          // Every candidate of this cell, and of the cells after it, is at least this far.
          if (cell_gap[jn] * kShrink >= best[kSurfelNeighbours - 1]) break;
          const uint32_t at = near[jn];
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
        const float radius = std::sqrt(best[kSurfelNeighbours - 1]) * inv_sqrt_k;
        out[order[i].second] = radius;
        if (density) {
          const float sigma = std::min(kDefaultSurfelScale * radius, 0.5f * static_cast<float>(h));
          const float inv2s2 = sigma > 0 ? 1.0f / (2.0f * sigma * sigma) : 0.0f;
          // The sum in the offsets' order, each cell's points in the sorted order: a skipped cell
          // or point would only have added 0.
          float sum = 0;
          for (std::size_t jn = 0; jn < nn; ++jn) {
            const uint32_t at = near[jn];
            if (cell_gap[jn] * kShrink * inv2s2 >= 2.0f || point_gap2(p, all_box[at]) * kShrink * inv2s2 >= 2.0f) continue;
            for (uint32_t jb = cell_begin[at]; jb < cell_begin[at + 1]; jb += kChunk) {
              const uint32_t len = std::min(kChunk, cell_begin[at + 1] - jb);
              V8 dx, dy, dz, dw;
              offsets8(dx, s0 + jb, x), offsets8(dy, s1 + jb, y), offsets8(dz, s2 + jb, z), offsets8(dw, s3 + jb, w);
              const V8 qq = (((dx * dx + dy * dy) + dz * dz) + dw * dw) * inv2s2;
              unsigned bits = 0;
              for (int t = 0; t < 8; ++t) bits |= (qq[t] < 2.0f ? 1u : 0u) << t;
              bits &= (1u << len) - 1u;
              // The points at 2σ or more add 0: only the others are added, in their order.
              for (; bits; bits &= bits - 1u) sum += std::exp(-qq[std::countr_zero(bits)]) - 0.135335283f;
            }
          }
          density[order[i].second] = sum;
        }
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
  // Weights 1/D normalised to a mean of 1. The point itself counts, so D >= 1 - e^-2; a D
  // below that (the neighbour search found no cell for a sparse, lattice-like sample, such as
  // preset d at depth 8, whose every weight was 0 and whose image was background) is the point
  // alone.
  constexpr float kSelf = 1.0f - 0.135335283f;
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
