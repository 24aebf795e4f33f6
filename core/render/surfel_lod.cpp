// The surfel level of detail: per point its 4-D cell; the points bucketed by a hash of their
// cell's block (a counting sort), each bucket's cells in a small table that keeps each cell's
// point nearest its centre; then the kept points gathered in their order.
#include "core/render/surfel_lod.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <stdexcept>

#if defined(__AVX512F__)
#include <immintrin.h>
#endif

#include "core/render/big_array.h"
#include "core/render/surfel.h"

namespace surf4 {
namespace {

constexpr uint64_t kEmpty = ~uint64_t{0};
// Cell offsets per axis fit 16 bits of the key, and all ones (kEmpty) is never a key.
constexpr double kMaxCells = 65534.0;

inline uint64_t mix(uint64_t h) {
  h ^= h >> 33;
  h *= 0xFF51AFD7ED558CCDull;
  h ^= h >> 33;
  h *= 0xC4CEB9FE1A85EC53ull;
  h ^= h >> 33;
  return h;
}

struct Extent {
  std::array<double, 4> lo{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
                           std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  std::array<double, 4> hi{-std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
                           -std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
};

// A point under a grid of side `side` (its cell's key bucket_points computes): its squared
// distance to the cell's centre (in cells², as the float's bits: non-negative floats order as
// their bits) and a hash of the point's 4 coordinates (which breaks ties by the
// point itself, not by where it sits in the set; positions alone, so that a set of positions
// selects as its whole point set does).
class Grid {
 public:
  Grid(const SplatPoints& P, double side) : inv_(1.0 / side) {
    const float* const pl[4] = {P.px.data(), P.py.data(), P.pz.data(), P.pw.data()};
    std::copy(pl, pl + 4, pl_);
  }
  uint32_t distance(std::size_t i) const {
    double d2 = 0;
    for (int k = 0; k < 4; ++k) {
      const double u = double(pl_[k][i]) * inv_;
      const double d = u - std::floor(u) - 0.5;
      d2 += d * d;
    }
    const float f = static_cast<float>(d2);
    uint32_t bits;
    std::memcpy(&bits, &f, 4);
    return bits;
  }
  uint64_t hash(std::size_t i) const {
    uint64_t h = 0x9E3779B97F4A7C15ull;
    for (int k = 0; k < 4; ++k) {
      uint32_t b;
      std::memcpy(&b, pl_[k] + i, 4);
      h = mix(h ^ b);
    }
    return h;
  }

 private:
  double inv_;
  const float* pl_[4];
};

constexpr std::size_t kBlock = std::size_t{1} << 14;

}  // namespace

double world_per_pixel(const View& view) {
  const double s = std::min(view.width, view.height);
  return 2.0 * kScreenHalfExtent / (view.scale * s);
}

namespace {

// A point in its bucket: its cell, its distance to the cell's centre, itself.
struct Entry {
  uint64_t key;
  uint32_t distance, index;
};

// A cell's best point so far in a bucket's table.
struct Best {
  uint64_t key;       // the cell (kEmpty: a free slot)
  uint32_t distance;  // the point's (Grid::distance)
  uint32_t index;     // the point
};

// A cell of side 2·side: its points and occupied cells.
struct Parent {
  uint64_t key;
  uint32_t points, cells;
};

// The finite points of a set under a grid of side `side` (grown, by doubling, until every axis
// spans at most kMaxCells cells), bucketed by a hash of their cell's block of 8^4 cells (a
// stable counting sort, block by block of points): each bucket is a few thousand points whose
// cells a small table holds, in cache. The grid's cells and blocks are anchored at the origin.
// With `stride` > 1 only every stride-th bucket is filled (where there are 64 × stride buckets
// or more), a sample of the blocks of space; `with_distance` fills Entry::distance.
struct Bucketed {
  double side = 0;
  std::optional<Grid> grid;
  BigArray<Entry> order;               // the points, bucket by bucket
  std::vector<std::size_t> bucket_at;  // bucket k: order[bucket_at[k], bucket_at[k + 1])
};

// The finite points' extent (finite_bounds), in double.
Extent finite_extent(const SplatPoints& P) {
  const FiniteBounds b = finite_bounds(P);
  Extent e;
  if (b.finite == 0) return e;
  for (int k = 0; k < 4; ++k) e.lo[k] = b.lo[k], e.hi[k] = b.hi[k];
  return e;
}

Bucketed bucket_points(const SplatPoints& P, const Extent& e, double side, bool with_distance, std::size_t stride = 1) {
  Bucketed out;
  const std::size_t n = P.count;
  if (!(side > 0) || !std::isfinite(side)) throw std::invalid_argument("the level of detail's cell side must be positive");
  const float* const pl[4] = {P.px.data(), P.py.data(), P.pz.data(), P.pw.data()};
  if (!(e.lo[0] <= e.hi[0])) return out;  // no finite point
  // The lowest cell rounded down to a multiple of 8 (so that blocks, and the coarser levels of
  // a count, are the origin's too).
  auto low = [](double x, double h) { return 8.0 * std::floor(std::floor(x / h) / 8.0); };
  auto span = [&](double h) {
    double most = 0;
    for (int k = 0; k < 4; ++k) most = std::max(most, std::floor(e.hi[k] / h) - low(e.lo[k], h));
    return most;
  };
  while (span(side) > kMaxCells) side *= 2;
  std::array<double, 4> base;
  for (int k = 0; k < 4; ++k) base[k] = low(e.lo[k], side);
  out.side = side;
  out.grid.emplace(P, side);
  const Grid& grid = *out.grid;

  const std::size_t blocks = (n + kBlock - 1) / kBlock;
  std::size_t buckets = 1;
  while (buckets * 2048 < n) buckets <<= 1;
  // Only every stride-th bucket is filled (a sample of the blocks of space, for a count).
  stride = buckets >= 64 * stride ? stride : 1;
  if (stride & (stride - 1)) throw std::invalid_argument("the bucket stride must be a power of two");
  std::vector<uint32_t> count(blocks * buckets, 0);
  auto bucket_of = [&](uint64_t k) {
    const uint64_t block_key = (k >> 3) & 0x1FFF1FFF1FFF1FFFull;
    return static_cast<std::size_t>(mix(block_key) & (buckets - 1));
  };
  // The keys of a block of points (kEmpty: not finite), in a loop without branches (a
  // non-finite coordinate is read as 0 and its key then replaced). They are computed twice, for
  // the count and for the placement, rather than kept: 8 bytes a point of fresh memory cost more.
  const double inv = 1.0 / side;
  auto block_keys = [&](std::size_t b, uint64_t* __restrict key) {
    const std::size_t i0 = b * kBlock, i1 = std::min(n, (b + 1) * kBlock), len = i1 - i0;
    std::size_t t = 0;
#if defined(__AVX512F__) && defined(__AVX512DQ__) && defined(__AVX512VL__)
    // 8 points at a time: the same double arithmetic lane by lane (so the same keys).
    const __m512d vinv = _mm512_set1_pd(inv);
    const __m512d vlo[4] = {_mm512_set1_pd(base[0]), _mm512_set1_pd(base[1]), _mm512_set1_pd(base[2]), _mm512_set1_pd(base[3])};
    const __m512i vshift[4] = {_mm512_set1_epi64(0), _mm512_set1_epi64(16), _mm512_set1_epi64(32), _mm512_set1_epi64(48)};
    for (; t + 8 <= len; t += 8) {
      __m256 v[4];
      __mmask8 fin = 0xFF;
      for (int a = 0; a < 4; ++a) {
        v[a] = _mm256_loadu_ps(pl[a] + i0 + t);
        fin &= _mm256_cmp_ps_mask(_mm256_sub_ps(v[a], v[a]), _mm256_setzero_ps(), _CMP_EQ_OQ);
      }
      __m512i k = _mm512_setzero_si512();
      for (int a = 0; a < 4; ++a) {
        const __m256 c = _mm256_maskz_mov_ps(fin, v[a]);  // a non-finite point's coordinates read as 0
        // (The maskz forms: the plain ones start from an undefined register GCC 12 warns about.)
        __m512d d = _mm512_mul_pd(_mm512_maskz_cvtps_pd(0xFF, c), vinv);
        d = _mm512_sub_pd(_mm512_maskz_roundscale_pd(0xFF, d, _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC), vlo[a]);
        k = _mm512_or_si512(k, _mm512_maskz_sllv_epi64(0xFF, _mm512_maskz_cvttpd_epi64(0xFF, d), vshift[a]));
      }
      _mm512_storeu_si512(key + t, _mm512_mask_mov_epi64(_mm512_set1_epi64(-1), fin, k));
    }
#endif
    for (; t < len; ++t) {
      const std::size_t i = i0 + t;
      const float x = pl[0][i], y = pl[1][i], z = pl[2][i], w = pl[3][i];
      const bool fin = (x - x == 0.0f) & (y - y == 0.0f) & (z - z == 0.0f) & (w - w == 0.0f);
      const float c[4] = {fin ? x : 0.0f, fin ? y : 0.0f, fin ? z : 0.0f, fin ? w : 0.0f};
      uint64_t k = 0;
      for (int a = 0; a < 4; ++a) k |= static_cast<uint64_t>(static_cast<int64_t>(std::floor(double(c[a]) * inv) - base[a])) << (16 * a);
      key[t] = fin ? k : kEmpty;
    }
    return len;
  };
  // Only the points of the sampled buckets are counted and placed.
  auto sampled = [&](uint64_t key) { return key != kEmpty && (bucket_of(key) & (stride - 1)) == 0; };
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, blocks, 1), [&](const tbb::blocked_range<std::size_t>& r) {
    std::vector<uint64_t> key(kBlock);
    for (std::size_t b = r.begin(); b != r.end(); ++b) {
      const std::size_t len = block_keys(b, key.data());
      uint32_t* c = count.data() + b * buckets;
      for (std::size_t t = 0; t < len; ++t)
        if (sampled(key[t])) ++c[bucket_of(key[t])];
    }
  });
  out.bucket_at.assign(buckets + 1, 0);
  std::size_t sum = 0;
  for (std::size_t k = 0; k < buckets; ++k) {
    out.bucket_at[k] = sum;
    for (std::size_t b = 0; b < blocks; ++b) {
      const uint32_t c = count[b * buckets + k];
      count[b * buckets + k] = static_cast<uint32_t>(sum);
      sum += c;
    }
  }
  out.bucket_at[buckets] = sum;
  out.order.allocate(sum);
  Entry* const order = out.order.data();
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, blocks, 1), [&](const tbb::blocked_range<std::size_t>& r) {
    std::vector<uint64_t> key(kBlock);
    for (std::size_t b = r.begin(); b != r.end(); ++b) {
      const std::size_t len = block_keys(b, key.data());
      uint32_t* c = count.data() + b * buckets;
      for (std::size_t t = 0; t < len; ++t) {
        if (!sampled(key[t])) continue;
        const std::size_t i = b * kBlock + t;
        order[c[bucket_of(key[t])]++] = Entry{key[t], with_distance ? grid.distance(i) : 0u, static_cast<uint32_t>(i)};
      }
    }
  });
  return out;
}

// The key of a cell's ancestor `levels` up (side × 2^levels).
inline uint64_t ancestor(uint64_t key, int levels) {
  const uint64_t field = (uint64_t{0xFFFF} >> levels) * 0x0001000100010001ull;
  return (key >> levels) & field;
}

// lod_select, with the mean points per occupied cell of each kept point's parent cell into
// `counts` (if given) and, with `radius` (one per point), its √(Σ r²) over its cell into
// `merged`.
BulkVector<uint32_t> select_cells(const SplatPoints& P, double side, const float* radius, BulkVector<float>* merged,
                                  BulkVector<float>* counts) {
  const std::size_t n = P.count;
  if (n == 0) return {};
  Bucketed bu = bucket_points(P, finite_extent(P), side, true);
  if (!bu.grid) return {};
  side = bu.side;
  const std::size_t blocks = (n + kBlock - 1) / kBlock;
  // Squared radii in fixed point, units of side²/2^24 (each capped so that 2^24 of them sum
  // without overflow).
  const double to_fixed = 16777216.0 / (side * side);
  auto fixed_r2 = [&](std::size_t i) {
    const double r = radius[i];
    return r > 0 ? static_cast<uint64_t>(std::min<long long>(std::llround(r * r * to_fixed), 1LL << 39)) : uint64_t{0};
  };

  // (2) Per bucket, each cell's best point: least squared distance to the centre, ties by the
  // hash of the point's bits (then, for points identical in both, the first in the bucket). The
  // table's slots are 16 bytes (a bucket's table stays in a core's cache); a cell's point count
  // and Σ r² sit in arrays beside it, written when the cell is first met.
  BigArray<uint8_t> keep(n);
  tbb::parallel_for(std::size_t{0}, blocks, [&](std::size_t b) {
    std::fill(keep.data() + b * kBlock, keep.data() + std::min(n, (b + 1) * kBlock), uint8_t{0});
  });
  BigArray<float> merged_of, count_of;  // written for the kept points only
  if (radius) merged_of.allocate(n);
  if (counts) count_of.allocate(n);
  const Grid& grid = *bu.grid;
  const std::size_t buckets = bu.bucket_at.size() - 1;
  const std::vector<std::size_t>& bucket_at = bu.bucket_at;
  const Entry* const order = bu.order.data();
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, buckets, 4), [&](const tbb::blocked_range<std::size_t>& r) {
    std::vector<Best> table;
    std::vector<uint32_t> cell_count;
    std::vector<uint64_t> cell_r2;
    std::vector<Parent> parents;
    std::vector<uint32_t> occupied;
    for (std::size_t k = r.begin(); k != r.end(); ++k) {
      const std::size_t b0 = bucket_at[k], b1 = bucket_at[k + 1];
      if (b0 == b1) continue;
      // A table for at most b1 − b0 cells at a load of at most 0.8 (a sample's cells hold 2.4
      // points on average, so about a third), the occupied slots listed as they are taken.
      std::size_t size = 16;
      while (size < (b1 - b0) + (b1 - b0) / 4 + 1) size <<= 1;
      table.assign(size, Best{kEmpty, 0, 0});
      cell_count.resize(size);
      if (radius) cell_r2.resize(size);
      occupied.clear();
      for (std::size_t j = b0; j < b1; ++j) {
        const uint32_t i = order[j].index;
        const uint64_t kk = order[j].key;
        std::size_t s = static_cast<std::size_t>(mix(kk)) & (size - 1);
        while (table[s].key != kEmpty && table[s].key != kk) s = (s + 1) & (size - 1);
        Best& best = table[s];
        const uint32_t d = order[j].distance;
        if (best.key == kEmpty) {
          best = Best{kk, d, i};
          cell_count[s] = 1;
          if (radius) cell_r2[s] = fixed_r2(i);
          occupied.push_back(static_cast<uint32_t>(s));
          continue;
        }
        ++cell_count[s];
        if (radius) cell_r2[s] += fixed_r2(i);
        if (d < best.distance || (d == best.distance && grid.hash(i) < grid.hash(best.index))) best.distance = d, best.index = i;
      }
      // Each cell's parent (the cell of side 2·side holding it, within the bucket's block): its
      // points and occupied cells.
      std::size_t psize = 16;
      if (counts) {
        while (psize < 2 * occupied.size()) psize <<= 1;
        parents.assign(psize, Parent{kEmpty, 0, 0});
      }
      auto parent_of = [&](uint64_t kk) -> Parent& {
        const uint64_t pk = ancestor(kk, 1);
        std::size_t s = static_cast<std::size_t>(mix(pk)) & (psize - 1);
        while (parents[s].key != kEmpty && parents[s].key != pk) s = (s + 1) & (psize - 1);
        parents[s].key = pk;
        return parents[s];
      };
      if (counts)
        for (const uint32_t s : occupied) {
          Parent& p = parent_of(table[s].key);
          p.points += cell_count[s], ++p.cells;
        }
      for (const uint32_t s : occupied) {
        const Best& best = table[s];
        keep[best.index] = 1;
        if (counts) {
          const Parent& p = parent_of(best.key);
          count_of[best.index] = static_cast<float>(double(p.points) / double(p.cells));
        }
        if (radius) merged_of[best.index] = static_cast<float>(std::sqrt(double(cell_r2[s]) / to_fixed));
      }
    }
  });
  bu.order = BigArray<Entry>();

  // (3) The kept points in their order.
  std::vector<std::size_t> block_at(blocks + 1, 0);
  tbb::parallel_for(std::size_t{0}, blocks, [&](std::size_t b) {
    std::size_t c = 0;
    for (std::size_t i = b * kBlock; i < std::min(n, (b + 1) * kBlock); ++i) c += keep[i];
    block_at[b + 1] = c;
  });
  for (std::size_t b = 0; b < blocks; ++b) block_at[b + 1] += block_at[b];
  // (Made without a serial zero-fill: every element is written below, in parallel.)
  BulkVector<uint32_t> kept(block_at[blocks]);
  if (radius) merged->resize(kept.size());
  if (counts) counts->resize(kept.size());
  tbb::parallel_for(std::size_t{0}, blocks, [&](std::size_t b) {
    std::size_t at = block_at[b];
    for (std::size_t i = b * kBlock; i < std::min(n, (b + 1) * kBlock); ++i) {
      if (!keep[i]) continue;
      if (radius) (*merged)[at] = merged_of[i];
      if (counts) (*counts)[at] = count_of[i];
      kept[at++] = static_cast<uint32_t>(i);
    }
  });
  return kept;
}


// Mean points per occupied cell at sides bu.side·2^l, l = 0..3 (the levels nest within a block).
std::array<double, 4> occupancy(const Bucketed& bu) {
  using Counts = std::array<std::size_t, 4>;
  const std::size_t buckets = bu.bucket_at.size() - 1;
  const Entry* const order = bu.order.data();
  const Counts cells = tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, buckets, 4), Counts{},
      [&](const tbb::blocked_range<std::size_t>& r, Counts acc) {
        std::vector<uint64_t> set, distinct, next;
        for (std::size_t k = r.begin(); k != r.end(); ++k) {
          const std::size_t b0 = bu.bucket_at[k], b1 = bu.bucket_at[k + 1];
          if (b0 == b1) continue;
          // The bucket's distinct cells, then those of each coarser level from the finer ones.
          distinct.clear();
          for (std::size_t j = b0; j < b1; ++j) distinct.push_back(order[j].key);
          for (int l = 0; l < 4; ++l) {
            std::size_t size = 16;
            while (size < 2 * distinct.size()) size <<= 1;
            set.assign(size, kEmpty);
            next.clear();
            for (const uint64_t fine : distinct) {
              const uint64_t key = l == 0 ? fine : ancestor(fine, 1);
              std::size_t s = static_cast<std::size_t>(mix(key)) & (size - 1);
              while (set[s] != kEmpty && set[s] != key) s = (s + 1) & (size - 1);
              if (set[s] == kEmpty) set[s] = key, next.push_back(key);
            }
            acc[static_cast<std::size_t>(l)] += next.size();
            distinct.swap(next);
          }
        }
        return acc;
      },
      [](Counts x, const Counts& y) {
        for (std::size_t l = 0; l < 4; ++l) x[l] += y[l];
        return x;
      });
  std::array<double, 4> mean{};
  const double points = static_cast<double>(bu.bucket_at.back());
  for (std::size_t l = 0; l < 4; ++l) mean[l] = cells[l] ? points / double(cells[l]) : 0.0;
  return mean;
}

}  // namespace

double lod_cell_side(const SplatPoints& P, double pixel, double per_cell) {
  if (!(pixel > 0) || !std::isfinite(pixel)) throw std::invalid_argument("the pixel size must be positive");
  if (!(per_cell >= 1) || !std::isfinite(per_cell)) throw std::invalid_argument("the points per cell must be at least 1");
  // The count runs on a quarter of the blocks of space (a hash of the block picks them).
  const Bucketed bu = bucket_points(P, finite_extent(P), kLodMinCellPixels * pixel, false, 4);
  if (!bu.grid) return kLodMinCellPixels * pixel;
  const std::array<double, 4> mean = occupancy(bu);
  // The side where the mean reaches kLodPointsPerCell, between the two levels that bracket it
  // (log-log interpolation: the mean grows about as the side squared where the sample is dense).
  if (mean[0] >= per_cell) return bu.side;
  for (int l = 0; l < 3; ++l) {
    const double a = mean[static_cast<std::size_t>(l)], b = mean[static_cast<std::size_t>(l) + 1];
    if (b < per_cell) continue;
    const double t = b > a ? std::log(per_cell / a) / std::log(b / a) : 0.0;
    return bu.side * std::exp2(l + std::clamp(t, 0.0, 1.0));
  }
  return bu.side * 8.0;
}

std::vector<uint32_t> lod_select(const SplatPoints& P, double side) {
  const BulkVector<uint32_t> kept = select_cells(P, side, nullptr, nullptr, nullptr);
  return std::vector<uint32_t>(kept.begin(), kept.end());
}

LodSelection lod_selection(const SplatPoints& P, double side) {
  if (!P.radius.empty() && P.radius.size() != P.count) throw std::invalid_argument("surfel radii: one per point expected");
  LodSelection sel;
  sel.kept = select_cells(P, side, P.radius.empty() ? nullptr : P.radius.data(), &sel.merged, &sel.counts);
  return sel;
}

void set_lod_footprints(SplatPoints& s, const LodSelection& sel, bool own_radii, double footprint) {
  if (!(footprint > 0) || !std::isfinite(footprint)) throw std::invalid_argument("the level of detail's footprint must be positive");
  const std::size_t m = sel.kept.size();
  if (s.count != m) throw std::invalid_argument("the kept set must hold the selection's points");
  // Each kept point's footprint factor: where the cells around it (its parent cell's) hold n
  // points on average, 1/√n of the kept set's radius, so that its σ is the sample's own (3 r of
  // the points it stands for: no blur), but at least `footprint` (what the more regular kept set
  // needs to close its gaps and blend without grain).
  auto factor = [&](std::size_t j) { return static_cast<float>(std::max(footprint, 1.0 / std::sqrt(double(sel.counts[j])))); };
  if (!own_radii) {
    // The kept set's own area-share radius is estimated by the backends (surfel_inputs), times this.
    s.radius = BigArray<float>();
    s.radius_scale.allocate(m);
    float* const out = s.radius_scale.data();
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, m, kBlock), [&](const tbb::blocked_range<std::size_t>& r) {
      for (std::size_t j = r.begin(); j != r.end(); ++j) out[j] = factor(j);
    });
  } else {
    // A point file's radii: the kept point stands for its cell's points, √(Σ r²).
    s.radius.allocate(m);
    float* const out = s.radius.data();
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, m, kBlock), [&](const tbb::blocked_range<std::size_t>& r) {
      for (std::size_t j = r.begin(); j != r.end(); ++j) out[j] = factor(j) * sel.merged[j];
    });
  }
}

SplatPoints thin_surfels(const SplatPoints& P, double side, double footprint) {
  if (!(footprint > 0) || !std::isfinite(footprint)) throw std::invalid_argument("the level of detail's footprint must be positive");
  const LodSelection sel = lod_selection(P, side);
  const BulkVector<uint32_t>& kept = sel.kept;
  const std::size_t m = kept.size();
  SplatPoints s;
  s.count = m;
  const BigArray<float>* from[14] = {&P.px, &P.py, &P.pz, &P.pw, &P.ax, &P.ay, &P.az,
                                     &P.aw, &P.bx, &P.by, &P.bz, &P.bw, &P.t,  &P.d};
  BigArray<float>* to[14] = {&s.px, &s.py, &s.pz, &s.pw, &s.ax, &s.ay, &s.az, &s.aw, &s.bx, &s.by, &s.bz, &s.bw, &s.t, &s.d};
  // (t and d may be absent from a point set made by hand: they stay absent.)
  bool present[14];
  for (int k = 0; k < 14; ++k) {
    present[k] = k < 12 || from[k]->size() == P.count;
    if (present[k]) to[k]->allocate(m);
  }
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, m, kBlock), [&](const tbb::blocked_range<std::size_t>& r) {
    for (int k = 0; k < 14; ++k) {
      if (!present[k]) continue;
      const float* src = from[k]->data();
      float* dst = to[k]->data();
      for (std::size_t j = r.begin(); j != r.end(); ++j) dst[j] = src[kept[j]];
    }
  });
  // A fresh id: the backends' caches of radii and weights belong to the point set they were made for.
  s.id = next_splat_points_id();
  set_lod_footprints(s, sel, !P.radius.empty(), footprint);
  return s;
}

}  // namespace surf4
