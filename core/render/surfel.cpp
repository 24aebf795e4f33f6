// The surfel radius and density estimate: k nearest neighbours in R4 on a Morton-ordered uniform
// grid at a sixteenth of the points (the sites), whose mean every point of a cell takes, then the
// density sum at every point. Each k-NN search looks at the occupied cells of its 3^4 only as far
// as their bounding boxes allow, 8 candidates at a time; each density runs 8 query points at a
// time against a list of the near points filtered to their box.
#include "core/render/surfel.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <limits>
#include <utility>
#include <vector>

#if defined(__AVX__) || defined(__BMI2__)
#include <immintrin.h>
#endif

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

// The 16 low bits of x moved to every fourth bit.
inline uint64_t spread4(uint64_t x) {
#if defined(__BMI2__)
  return _pdep_u64(x, 0x1111111111111111ull);
#else
  x &= 0xFFFFu;
  x = (x | (x << 24)) & 0x000000FF000000FFull;
  x = (x | (x << 12)) & 0x000F000F000F000Full;
  x = (x | (x << 6)) & 0x0303030303030303ull;
  x = (x | (x << 3)) & 0x1111111111111111ull;
  return x;
#endif
}

inline uint64_t morton4(uint32_t a, uint32_t b, uint32_t c, uint32_t d) {
  return spread4(a) | (spread4(b) << 1) | (spread4(c) << 2) | (spread4(d) << 3);
}

// The 16 bits of x at every fourth bit moved back together (the inverse of spread4).
inline uint32_t compact4(uint64_t x) {
#if defined(__BMI2__)
  return static_cast<uint32_t>(_pext_u64(x, 0x1111111111111111ull));
#else
  x &= 0x1111111111111111ull;
  x = (x | (x >> 3)) & 0x0303030303030303ull;
  x = (x | (x >> 6)) & 0x000F000F000F000Full;
  x = (x | (x >> 12)) & 0x000000FF000000FFull;
  x = (x | (x >> 24)) & 0xFFFFu;
  return static_cast<uint32_t>(x);
#endif
}

// Open addressing: Morton prefix of a cell -> its index among the occupied cells (key and
// value side by side, so that a lookup reads one cache line). Key is uint32_t where the
// prefixes fit (8-byte slots: half the table, which then stays in a core's cache).
template <typename Key>
class CellTable {
 public:
  explicit CellTable(std::size_t cells) {
    std::size_t size = 16;
    while (size < 2 * cells) size <<= 1;
    mask_ = size - 1;
    slots_.assign(size, Slot{kEmpty, 0});
    occupied_.assign(size / 8, 0);  // 4 bits per slot
  }
  void insert(uint64_t key, uint32_t value) {
    if (key == kEmpty) {  // the top corner's cell at level 16 (a 64-bit key of all ones)
      top_ = value;
      return;
    }
    const std::size_t bit = mark(key);
    occupied_[bit / 64] |= uint64_t{1} << (bit % 64);
    std::size_t h = hash(key);
    while (slots_[h].key != kEmpty) h = (h + 1) & mask_;
    slots_[h] = Slot{static_cast<Key>(key), value};
  }
  // The index of `key`, or -1.
  int64_t find(uint64_t key) const {
    if (key == kEmpty) return top_;
    const std::size_t bit = mark(key);
    if (!((occupied_[bit / 64] >> (bit % 64)) & 1u)) return -1;
    for (std::size_t h = hash(key);; h = (h + 1) & mask_) {
      if (slots_[h].key == key) return slots_[h].value;
      if (slots_[h].key == kEmpty) return -1;
    }
  }

 private:
  static constexpr Key kEmpty = ~Key{0};
  struct Slot {
    Key key;
    uint32_t value;
  };
  std::size_t hash(uint64_t key) const { return static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ull) >> 20) & mask_; }
  // Most lookups are for empty cells (a sheet meets about a fifth of a cell's 3^4): a bit per
  // key hash, 4 per slot (a table of 2^17 slots has 64 KiB of them, which stay in L1/L2), answers
  // most of them without reading the table.
  std::size_t mark(uint64_t key) const { return static_cast<std::size_t>((key * 0xD6E8FEB86659FD93ull) >> 32) & (4 * mask_ + 3); }
  std::size_t mask_ = 0;
  std::vector<Slot> slots_;
  std::vector<uint64_t> occupied_;
  int64_t top_ = -1;  // the value of the key kEmpty, which the slots cannot hold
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
  uint32_t kind;  // selection() (in the record's padding), then the rank in its cell's Morton order
  bool operator<(const Keyed& o) const { return first < o.first || (first == o.first && second < o.second); }
};

// Sorts key[0..m) (a code's high 32 bits over a 32-bit position) by its high half, ties in
// position order: a stable LSD radix sort, three passes of 11 bits, in parallel over fixed
// blocks (the same result for every thread count). Returns where the sorted keys are (key or
// spare).
uint64_t* radix_sort_high(uint64_t* key, uint64_t* spare, std::size_t m) {
  constexpr std::size_t kRadixBlock = std::size_t{1} << 16;
  constexpr std::size_t kDigits = 2048;
  const std::size_t blocks = (m + kRadixBlock - 1) / kRadixBlock;
  std::vector<std::array<uint32_t, kDigits>> count(blocks);
  for (int pass = 0; pass < 3; ++pass) {
    const int at = 32 + 11 * pass;
    tbb::parallel_for(std::size_t{0}, blocks, [&](std::size_t bl) {
      std::array<uint32_t, kDigits>& c = count[bl];
      c.fill(0);
      for (std::size_t i = bl * kRadixBlock; i < std::min(m, (bl + 1) * kRadixBlock); ++i) ++c[(key[i] >> at) & (kDigits - 1)];
    });
    // Each block's start per digit, digits in order, blocks in order within a digit; a pass
    // whose digit is the same everywhere moves nothing.
    uint32_t sum = 0;
    bool moves = true;
    for (std::size_t d = 0; d < kDigits; ++d) {
      std::size_t digit_total = 0;
      for (std::size_t bl = 0; bl < blocks; ++bl) {
        const uint32_t c = count[bl][d];
        count[bl][d] = sum, sum += c, digit_total += c;
      }
      if (digit_total == m) moves = false;
    }
    if (!moves) continue;
    tbb::parallel_for(std::size_t{0}, blocks, [&](std::size_t bl) {
      std::array<uint32_t, kDigits>& c = count[bl];
      for (std::size_t i = bl * kRadixBlock; i < std::min(m, (bl + 1) * kRadixBlock); ++i)
        spare[c[(key[i] >> at) & (kDigits - 1)]++] = key[i];
    });
    std::swap(key, spare);
  }
  return key;
}

// Sorts each run of records with equal high 32 bits of their codes (a few points: a cell of
// level 8) by (code, index), in place; after radix_sort_high, order[0..m) is then sorted as a
// comparison sort by (code, index) would sort it.
void sort_runs(Keyed* order, std::size_t m) {
  constexpr std::size_t kRunBlock = std::size_t{1} << 16;
  const std::size_t blocks = (m + kRunBlock - 1) / kRunBlock;
  tbb::parallel_for(std::size_t{0}, blocks, [&](std::size_t bl) {
    // A block sorts the runs that start in it.
    const auto high = [&](std::size_t i) { return order[i].first >> 32; };
    std::size_t i = bl * kRunBlock;
    const std::size_t end = std::min(m, (bl + 1) * kRunBlock);
    while (i > 0 && i < end && high(i) == high(i - 1)) ++i;
    while (i < end) {
      std::size_t j = i + 1;
      while (j < m && high(j) == high(i)) ++j;
      if (j - i > 32) std::sort(order + i, order + j);
      else
        for (std::size_t a = i + 1; a < j; ++a) {
          const Keyed v = order[a];
          std::size_t c = a;
          for (; c > i && v < order[c - 1]; --c) order[c] = order[c - 1];
          order[c] = v;
        }
      i = j;
    }
  });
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
constexpr V8 kOne = {1, 1, 1, 1, 1, 1, 1, 1};

// The offsets p[0..kChunk) − x of one coordinate (through references: a vector argument or
// result would depend on the target's vector ABI).
inline void offsets8(V8& out, const float* p, float x) {
  std::memcpy(&out, p, sizeof out);
  out -= x;
}

// The lanes of v below `limit` (false for NaN), as bits.
inline unsigned below(const V8& v, float limit) {
#if defined(__AVX512F__) && defined(__AVX512VL__)
  return _mm256_cmp_ps_mask(reinterpret_cast<__m256>(v), _mm256_set1_ps(limit), _CMP_LT_OQ);
#elif defined(__AVX__)
  return static_cast<unsigned>(_mm256_movemask_ps(_mm256_cmp_ps(reinterpret_cast<__m256>(v), _mm256_set1_ps(limit), _CMP_LT_OQ)));
#else
  unsigned bits = 0;
  for (uint32_t t = 0; t < kChunk; ++t) bits |= (v[t] < limit ? 1u : 0u) << t;
  return bits;
#endif
}

// Appends to dst (from n on) the points of src[0..count) (four planes) whose squared distance
// to `box`, times `inv`, is below `limit`: kChunk at a time, branch-free. src is read, and dst
// written, up to kChunk past the end (padding). Returns the new n.
inline std::size_t keep_near(const float* const src[4], std::size_t count, const CellBox& box, float inv, float limit,
                             float* const dst[4], std::size_t n) {
  const V8 zero = {};
  V8 lo[4], hi[4];
  for (int k = 0; k < 4; ++k) lo[k] = zero + box.lo[k], hi[k] = zero + box.hi[k];
  for (std::size_t jb = 0; jb < count; jb += kChunk) {
    V8 v[4], g2 = zero;
    for (int k = 0; k < 4; ++k) {
      std::memcpy(&v[k], src[k] + jb, sizeof v[k]);
      V8 g = lo[k] - v[k] > v[k] - hi[k] ? lo[k] - v[k] : v[k] - hi[k];
      g = g > zero ? g : zero;
      g2 += g * g;
    }
    g2 *= inv;
    // (A NaN, from an infinite inv at a gap of 0, drops a point whose every term is 0.)
    unsigned bits = below(g2, limit);
    if (count - jb < kChunk) bits &= (1u << (count - jb)) - 1u;
#if defined(__AVX512F__) && defined(__AVX512VL__)
    for (int k = 0; k < 4; ++k)
      _mm256_storeu_ps(dst[k] + n, _mm256_maskz_compress_ps(static_cast<__mmask8>(bits), reinterpret_cast<__m256>(v[k])));
    n += static_cast<std::size_t>(std::popcount(bits));
#else
    for (uint32_t t = 0; t < kChunk; ++t) {
      for (int k = 0; k < 4; ++k) dst[k][n] = v[k][t];
      n += (bits >> t) & 1u;
    }
#endif
  }
  return n;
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

void estimate_surfel_radii(const SplatPoints& P, float* out, float* weight, const float* footprint_radius,
                           const float* footprint_scale) {
  float* density = weight;
  const std::size_t n = P.count;
  const float* pl[4] = {P.px.data(), P.py.data(), P.pz.data(), P.pw.data()};
  auto finite = [&](std::size_t i) {
    return std::isfinite(pl[0][i]) && std::isfinite(pl[1][i]) && std::isfinite(pl[2][i]) && std::isfinite(pl[3][i]);
  };
  // Every finite point's radius and density are written below; the others (and every point
  // where the estimate stops early) keep these.
  auto defaults = [&] {
    std::fill(out, out + n, 0.0f);
    if (weight) std::fill(weight, weight + n, 1.0f);
  };
  const FiniteBounds b = finite_bounds(P);
  if (b.finite < 2) return defaults();
  if (b.finite < n) defaults();
  double side = 0;
  for (int k = 0; k < 4; ++k) side = std::max(side, double(b.hi[k]) - double(b.lo[k]));
  if (!(side > 0) || !std::isfinite(side)) return defaults();

  // Quantise to 16 bits per axis of the cube [lo, lo + side] and sort by Morton code: a cell of
  // level j (side side/2^j) is then a run of equal code prefixes.
  const double to_q = 65535.0 / side;
  // In blocks: each block's finite points, counted, then written from the block's offset, so
  // that `order` lists them in index order as a serial loop would.
  constexpr std::size_t kBlock = std::size_t{1} << 14;
  const std::size_t blocks = (n + kBlock - 1) / kBlock;
  const std::size_t m = b.finite;
  std::vector<std::size_t> block_at(blocks + 1, 0);
  if (m == n)
    for (std::size_t bl = 0; bl <= blocks; ++bl) block_at[bl] = std::min(n, bl * kBlock);
  else {
    tbb::parallel_for(std::size_t{0}, blocks, [&](std::size_t bl) {
      std::size_t count = 0;
      for (std::size_t i = bl * kBlock; i < std::min(n, (bl + 1) * kBlock); ++i) count += finite(i);
      block_at[bl + 1] = count;
    });
    for (std::size_t bl = 0; bl < blocks; ++bl) block_at[bl + 1] += block_at[bl];
  }
  // The sorted positions' planes (below), relative to lo, with kChunk floats past the end of
  // each (read by the last run's vector, unused). Before them the same memory holds the sort's
  // two arrays of 64-bit keys (16 bytes a point either way): one fresh allocation fewer (each
  // first touch of a page costs).
  const std::size_t plane = m + kChunk;
  BigArray<float> s_store(4 * plane);
  static_assert(sizeof(float) * 4 >= 2 * sizeof(uint64_t));
  uint64_t* const key = reinterpret_cast<uint64_t*>(s_store.data());
  // A key is a code's high 32 bits over the point's index; the low bits and the selection are
  // computed again from the coordinates once the keys are sorted (cheaper than the pages of
  // three more arrays). The index of the at-th finite point is `at` when every point is finite.
  const bool all_finite = m == n;
  BigArray<uint32_t> index_store(all_finite ? 0 : m);
  uint32_t* const index = index_store.data();
  auto code_of = [&](std::size_t i) {
    uint32_t q[4];
    for (int k = 0; k < 4; ++k) q[k] = static_cast<uint32_t>(std::clamp((double(pl[k][i]) - b.lo[k]) * to_q, 0.0, 65535.0));
    return morton4(q[0], q[1], q[2], q[3]);
  };
  tbb::parallel_for(std::size_t{0}, blocks, [&](std::size_t bl) {
    std::size_t at = block_at[bl];
    for (std::size_t i = bl * kBlock; i < std::min(n, (bl + 1) * kBlock); ++i) {
      if (!all_finite) {
        if (!finite(i)) continue;
        index[at] = static_cast<uint32_t>(i);
      }
      key[at] = (code_of(i) >> 32 << 32) | static_cast<uint64_t>(at);
      ++at;
    }
  });
  // Sorted by (code, index): the positions are in index order.
  BigArray<Keyed> order_store(m);
  Keyed* const order = order_store.data();
  {
    const uint64_t* const sorted = radix_sort_high(key, key + m, m);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, m, 1 << 14), [&](const tbb::blocked_range<std::size_t>& r) {
      for (std::size_t i = r.begin(); i != r.end(); ++i) {
        const std::size_t pos = sorted[i] & 0xFFFFFFFFu;
        const uint32_t at = all_finite ? static_cast<uint32_t>(pos) : index[pos];
        order[i] = {code_of(at), at, selection(pl[0][at], pl[1][at], pl[2][at], pl[3][at])};
      }
    });
    sort_runs(order, m);
  }
  // Freed before the search's own arrays are made (the peak memory of a render).
  index_store = BigArray<uint32_t>();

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

  // The runs of equal prefix in `order`: each block's starts counted, then written from the
  // block's offset.
  const std::size_t sorted_blocks = (m + kBlock - 1) / kBlock;
  auto starts = [&](std::size_t i) { return i == 0 || cell_of(order[i].first) != cell_of(order[i - 1].first); };
  std::vector<std::size_t> starts_at(sorted_blocks + 1, 0);
  tbb::parallel_for(std::size_t{0}, sorted_blocks, [&](std::size_t bl) {
    std::size_t count = 0;
    for (std::size_t i = bl * kBlock; i < std::min(m, (bl + 1) * kBlock); ++i) count += starts(i);
    starts_at[bl + 1] = count;
  });
  for (std::size_t bl = 0; bl < sorted_blocks; ++bl) starts_at[bl + 1] += starts_at[bl];
  const std::size_t cells = starts_at[sorted_blocks];
  // The per-cell arrays are slices of one block (huge pages, reused from the store): as a dozen
  // vectors of tens to hundreds of KiB each they faulted in about a thousand fresh 4 KiB pages
  // in a one-shot render. Each array's elements are all written before they are read.
  // The near lists have room for all 3^4 cells of every cell; only what they use is touched.
  const std::size_t cell_bytes = (cells + 1) * (5 * sizeof(uint32_t) + sizeof(float) + sizeof(uint8_t) + 3 * sizeof(CellBox)) +
                                 81 * cells * (sizeof(uint32_t) + sizeof(float)) + 16 * 64;
  BigArray<std::byte> cell_store(cell_bytes);
  std::size_t cell_used = 0;
  const auto slice = [&]<typename T>(T*& out, std::size_t count) {
    out = reinterpret_cast<T*>(cell_store.data() + cell_used);
    cell_used += (count * sizeof(T) + 63) / 64 * 64;
  };
  uint32_t *cell_begin, *site_end, *cand_end, *near_at, *near_cell;
  float *site_sum, *near_gap;
  uint8_t* near_count;
  CellBox *site_box, *cand_box, *all_box;
  slice(cell_begin, cells + 1), slice(site_end, cells), slice(cand_end, cells), slice(near_at, cells);
  slice(site_sum, cells), slice(near_count, cells);
  slice(site_box, cells), slice(cand_box, cells), slice(all_box, cells);
  slice(near_cell, 81 * cells), slice(near_gap, 81 * cells);
  tbb::parallel_for(std::size_t{0}, sorted_blocks, [&](std::size_t bl) {
    std::size_t at = starts_at[bl];
    for (std::size_t i = bl * kBlock; i < std::min(m, (bl + 1) * kBlock); ++i)
      if (starts(i)) cell_begin[at++] = static_cast<uint32_t>(i);
  });
  cell_begin[cells] = static_cast<uint32_t>(m);
  // Within each cell, the sites first, then the other candidates, then the rest (each part in
  // the Morton order).
  const std::size_t total_candidates = tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, cells, 256), std::size_t{0},
      [&](const tbb::blocked_range<std::size_t>& r, std::size_t acc) {
        std::vector<Keyed> cand, rest;
        for (std::size_t c = r.begin(); c != r.end(); ++c) {
          cand.clear(), rest.clear();
          uint32_t at = cell_begin[c];
          for (uint32_t i = cell_begin[c]; i < cell_begin[c + 1]; ++i) {
            // From here on `kind` holds the point's rank in the cell's Morton order.
            Keyed e = order[i];
            const uint32_t kind = e.kind;
            e.kind = i - cell_begin[c];
            if (kind == 2) order[at++] = e;
            else if (kind == 1) cand.push_back(e);
            else rest.push_back(e);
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
  if (total_candidates <= static_cast<std::size_t>(kSurfelNeighbours)) return defaults();
  const float fraction = static_cast<float>(double(total_candidates) / double(m));
  // Positions in sorted order, relative to lo (cells' neighbours are then near in memory).
  float* const s[4] = {s_store.data(), s_store.data() + plane, s_store.data() + 2 * plane, s_store.data() + 3 * plane};
  for (int k = 0; k < 4; ++k) std::fill(s[k] + m, s[k] + plane, 0.0f);
  // Each cell's bounding boxes (in the sorted positions' coordinates) of its sites, its
  // candidates and all its points: a cell whose box lies at least the current k-th distance (or
  // 2σ, or the nearest site so far) away from a point holds nothing that point's search would
  // take, and is skipped. (Made cell by cell as the positions are written.)
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cells, 256), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t c = r.begin(); c != r.end(); ++c) {
      CellBox sb, cb, ab;
      for (uint32_t i = cell_begin[c]; i < cell_begin[c + 1]; ++i) {
        CellBox& bx = i < site_end[c] ? sb : i < cand_end[c] ? cb : ab;
        const uint32_t at = order[i].second;
        for (int k = 0; k < 4; ++k) {
          const float v = pl[k][at] - b.lo[k];
          s[k][i] = v;
          bx.lo[k] = std::min(bx.lo[k], v), bx.hi[k] = std::max(bx.hi[k], v);
        }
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

  // Each cell's occupied cells among its 3^4, in the order of the offsets (the order of the
  // density sums), with the squared gap between the two cells' boxes: gathered per run of kRun
  // cells, then copied to near_cell and near_gap at near_at[c], near_count[c] long (the runs'
  // places there depend on the threads' timing, their contents do not).
  constexpr std::size_t kRun = 128;
  const std::size_t runs = (cells + kRun - 1) / kRun;
  struct NearList {
    std::vector<uint32_t> cell;
    std::vector<float> gap;
  };
  std::atomic<std::size_t> near_used{0};
  auto gather = [&](std::size_t c, NearList& list, const auto& table) {
    // The cell's integer coordinates, from its first point's code, and the Morton bits of each
    // coordinate's three neighbours (below, at, above; all ones outside the grid).
    const uint64_t code = order[cell_begin[c]].first;
    uint64_t bits[4][3];
    for (int k = 0; k < 4; ++k) {
      const int q = static_cast<int>(compact4(code >> k) >> qshift);
      for (int o = 0; o < 3; ++o)
        bits[k][o] = q + o - 1 >= 0 && q + o - 1 <= top ? spread4(static_cast<uint32_t>(q + o - 1)) << k : ~uint64_t{0};
    }
    near_at[c] = static_cast<uint32_t>(list.cell.size());
    // The offsets in the order d = o0 + 3·o1 + 9·o2 + 27·o3.
    for (int o3 = 0; o3 < 3; ++o3) {
      if (bits[3][o3] == ~uint64_t{0}) continue;
      for (int o2 = 0; o2 < 3; ++o2) {
        if (bits[2][o2] == ~uint64_t{0}) continue;
        for (int o1 = 0; o1 < 3; ++o1) {
          if (bits[1][o1] == ~uint64_t{0}) continue;
          const uint64_t high = bits[3][o3] | bits[2][o2] | bits[1][o1];
          for (int o0 = 0; o0 < 3; ++o0) {
            if (bits[0][o0] == ~uint64_t{0}) continue;
            const int64_t at = table.find(high | bits[0][o0]);
            if (at < 0) continue;
            list.cell.push_back(static_cast<uint32_t>(at));
            list.gap.push_back(box_gap2(all_box[c], all_box[static_cast<std::size_t>(at)]));
          }
        }
      }
    }
    near_count[c] = static_cast<uint8_t>(list.cell.size() - near_at[c]);
  };
  // One cell's near cells (`count` of them, cells and gaps), and the order of the searches: the
  // cell itself first (its candidates bring the k-th distance down at once), then the others in
  // the list's order (each one skipped when its gap is beyond the k-th distance so far; the k-th
  // distance does not depend on the order its candidates are seen in).
  struct Near {
    const uint32_t* cell;
    const float* gap;
    int count;
    uint8_t by_distance[81];
  };
  auto near_of = [&](std::size_t c) {
    Near nb;
    nb.cell = near_cell + near_at[c];
    nb.gap = near_gap + near_at[c];
    nb.count = near_count[c];
    int at = 1;
    nb.by_distance[0] = 0;
    for (int j = 0; j < nb.count; ++j)
      if (nb.cell[j] == c) nb.by_distance[0] = static_cast<uint8_t>(j);
      else nb.by_distance[at++] = static_cast<uint8_t>(j);
    return nb;
  };

  // The k-NN radius at sorted point i of a cell with neighbourhood nb.
  auto knn_radius = [&](uint32_t i, const Near& nb) {
    const float x = s0[i], y = s1[i], z = s2[i], w = s3[i];
    const float p[4] = {x, y, z, w};
    // The k least squared distances so far, ascending, as one vector: a new one goes in by a
    // shift and a min/max per lane, without a branch.
    static_assert(kSurfelNeighbours == static_cast<int>(kChunk), "the k nearest are one vector");
    using I8 = int32_t __attribute__((vector_size(4 * kChunk)));
    const V8 below_all = V8{} - std::numeric_limits<float>::infinity();
    V8 best = V8{} + h2;
    float kth = h2;
    for (int o = 0; o < nb.count; ++o) {
      const int jn = nb.by_distance[o];
      // Every candidate of this cell is at least this far.
      if (nb.gap[jn] * kShrink >= kth) continue;
      const uint32_t at = nb.cell[jn];
      if (point_gap2(p, cand_box[at]) * kShrink >= kth) continue;
      for (uint32_t jb = cell_begin[at]; jb < cand_end[at]; jb += kChunk) {
        // The squared distances of kChunk candidates as one vector (lanes past the end unused).
        const uint32_t len = std::min(kChunk, cand_end[at] - jb);
        V8 dx, dy, dz, dw;
        offsets8(dx, s0 + jb, x), offsets8(dy, s1 + jb, y), offsets8(dz, s2 + jb, z), offsets8(dw, s3 + jb, w);
        const V8 d2 = ((dx * dx + dy * dy) + dz * dz) + dw * dw;
        unsigned bits = below(d2, kth);
        bits &= (1u << len) - 1u;
        if (i >= jb && i < jb + len) bits &= ~(1u << (i - jb));
        for (; bits; bits &= bits - 1u) {
          const float v = d2[std::countr_zero(bits)];
          if (!(v < kth)) continue;
          const V8 vv = V8{} + v;
          V8 shifted = __builtin_shuffle(best, below_all, I8{8, 0, 1, 2, 3, 4, 5, 6});
          shifted = shifted > vv ? shifted : vv;
          best = best < shifted ? best : shifted;
          kth = best[kSurfelNeighbours - 1];
        }
      }
    }
    return std::sqrt(kth) * inv_sqrt_k;
  };

  // (1) Every cell's neighbourhood, and the radius at its sites.
  // site_sum: the sum of each cell's site radii.
  auto neighbourhoods = [&](auto&& table) {
    for (std::size_t c = 0; c < cells; ++c) table.insert(cell_of(order[cell_begin[c]].first), static_cast<uint32_t>(c));
    tbb::parallel_for(std::size_t{0}, runs, [&](std::size_t run) {
      NearList list;
      const std::size_t end = std::min(cells, (run + 1) * kRun);
      list.cell.reserve(24 * kRun), list.gap.reserve(24 * kRun);
      for (std::size_t c = run * kRun; c < end; ++c) gather(c, list, table);
      const std::size_t at = near_used.fetch_add(list.cell.size());
      std::copy(list.cell.begin(), list.cell.end(), near_cell + at);
      std::copy(list.gap.begin(), list.gap.end(), near_gap + at);
      for (std::size_t c = run * kRun; c < end; ++c) near_at[c] += static_cast<uint32_t>(at);
    });
  };
  // A level-j prefix has 4j bits: 32-bit keys (all ones is the empty slot) up to level 7.
  if (level <= 7) neighbourhoods(CellTable<uint32_t>(cells));
  else neighbourhoods(CellTable<uint64_t>(cells));
  tbb::parallel_for(std::size_t{0}, runs, [&](std::size_t run) {
    const std::size_t end = std::min(cells, (run + 1) * kRun);
    for (std::size_t c = run * kRun; c < end; ++c) {
      site_sum[c] = 0;
      if (site_end[c] == cell_begin[c]) continue;
      const Near nb = near_of(c);
      float sum = 0;
      for (uint32_t i = cell_begin[c]; i < site_end[c]; ++i) sum += knn_radius(i, nb);
      site_sum[c] = sum;
    }
  });

  // (2) Each cell's radius: the mean over its sites, or over the sites of its 3^4 cells where it
  // has none (each point its own k-NN radius where they have none either); then every point's
  // density for that radius. Per cell, the points of its near cells within 2σ of its box are
  // listed once (the candidates), and its points run kChunk at a time against them, one point
  // per lane: each lane's sum runs over the list in order (cells in the offsets' order, each
  // cell's points in their sorted order), a candidate beyond 2σ of that lane's point adds 0.
  struct Scratch {
    std::vector<float> radius, inv;
    std::vector<float> cx, gx;  // the cell's list and a run's, four planes of `room` each
    std::vector<uint32_t> lanes;
  };
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cells, 64), [&](const tbb::blocked_range<std::size_t>& r) {
    Scratch sc;
    for (std::size_t c = r.begin(); c != r.end(); ++c) {
      const uint32_t* const ncell = near_cell + near_at[c];
      const float* const ngap = near_gap + near_at[c];
      const int ncount = near_count[c];
      double sum = site_sum[c];
      std::size_t count = site_end[c] - cell_begin[c];
      if (count == 0)
        for (int j = 0; j < ncount; ++j) sum += site_sum[ncell[j]], count += site_end[ncell[j]] - cell_begin[ncell[j]];
      const float cell_radius = count ? static_cast<float>(sum / double(count)) : 0.0f;
      const uint32_t b0 = cell_begin[c], b1 = cell_begin[c + 1], len = b1 - b0;
      sc.radius.assign(len, cell_radius);
      if (!count) {
        const Near nb = near_of(c);
        for (uint32_t i = b0; i < b1; ++i) sc.radius[i - b0] = knn_radius(i, nb);
      }
      for (uint32_t i = b0; i < b1; ++i) out[order[i].second] = sc.radius[i - b0];
      if (!density) continue;
      // Each point's 1/σ², padded to whole vectors; the cell's least (its widest kernel)
      // bounds the list.
      sc.inv.assign((len + kChunk - 1) / kChunk * kChunk, 0.0f);
      float inv_min = std::numeric_limits<float>::infinity();
      for (uint32_t t = 0; t < len; ++t) {
        const uint32_t idx = order[b0 + t].second;
        const float r = footprint_radius ? footprint_radius[idx] : footprint_scale ? footprint_scale[idx] * sc.radius[t] : sc.radius[t];
        const float sigma = std::min(kDefaultSurfelScale * r, 0.5f * static_cast<float>(h));
        sc.inv[t] = sigma > 0 ? 1.0f / (sigma * sigma) : 0.0f;
        inv_min = std::min(inv_min, sc.inv[t]);
      }
      const CellBox& box = all_box[c];
      // The list: the points of the near cells within 2σ of the cell's box, kChunk tested at a
      // time and appended branch-free (each run writes kChunk slots, keeps those that pass).
      const float limit = 4.0f / kShrink;
      std::size_t room = kChunk;
      for (int jn = 0; jn < ncount; ++jn)
        if (!(ngap[jn] * inv_min >= limit)) room += cell_begin[ncell[jn] + 1] - cell_begin[ncell[jn]];
      if (sc.cx.size() < 4 * room) sc.cx.resize(4 * room), sc.gx.resize(4 * room);
      float* const list_at[4] = {sc.cx.data(), sc.cx.data() + room, sc.cx.data() + 2 * room, sc.cx.data() + 3 * room};
      std::size_t nc = 0;
      for (int jn = 0; jn < ncount; ++jn) {
        if (ngap[jn] * inv_min >= limit) continue;
        const uint32_t at = ncell[jn];
        const float* const src[4] = {s0 + cell_begin[at], s1 + cell_begin[at], s2 + cell_begin[at], s3 + cell_begin[at]};
        nc = keep_near(src, cell_begin[at + 1] - cell_begin[at], box, inv_min, limit, list_at, nc);
      }
      // The cell's points in the Morton order (their ranks in it, kept by the partition above), so
      // that each run of kChunk lanes is a small patch with a small box: the list filtered to that
      // box is about half as long.
      sc.lanes.resize(len);
      for (uint32_t t = 0; t < len; ++t) sc.lanes[order[b0 + t].kind] = b0 + t;
      float* const group_at[4] = {sc.gx.data(), sc.gx.data() + room, sc.gx.data() + 2 * room, sc.gx.data() + 3 * room};
      const float* const list_src[4] = {list_at[0], list_at[1], list_at[2], list_at[3]};
      for (uint32_t g = 0; g < len; g += kChunk) {
        const uint32_t glen = std::min(kChunk, len - g);
        V8 qx = {}, qy = {}, qz = {}, qw = {}, inv = {};
        CellBox gbox;
        float ginv = std::numeric_limits<float>::infinity();
        for (uint32_t t = 0; t < glen; ++t) {
          const uint32_t i = sc.lanes[g + t];
          const float p[4] = {s0[i], s1[i], s2[i], s3[i]};
          qx[t] = p[0], qy[t] = p[1], qz[t] = p[2], qw[t] = p[3];
          inv[t] = sc.inv[i - b0];
          ginv = std::min(ginv, inv[t]);
          for (int k = 0; k < 4; ++k) gbox.lo[k] = std::min(gbox.lo[k], p[k]), gbox.hi[k] = std::max(gbox.hi[k], p[k]);
        }
        const std::size_t ng = keep_near(list_src, nc, gbox, ginv, limit, group_at, 0);
        const float* const cx = group_at[0];
        const float* const cy = group_at[1];
        const float* const cz = group_at[2];
        const float* const cw = group_at[3];
        // t = q/4 directly: d²·(1/(4σ²)) is d²/σ² times 1/4 bit for bit.
        const V8 inv4 = inv * 0.25f;
        V8 acc = {};
        for (std::size_t j = 0; j < ng; ++j) {
          const V8 dx = cx[j] - qx, dy = cy[j] - qy, dz = cz[j] - qz, dw = cw[j] - qw;
          const V8 t = (((dx * dx + dy * dy) + dz * dz) + dw * dw) * inv4;
          // The footprint's own profile (core/shade/shading.glsl); clamped to t = 1 (q = 4),
          // where it is exactly 0.
          acc += shade::surf4_surfel_profile_t(t < kOne ? t : kOne);
        }
        for (uint32_t t = 0; t < glen; ++t) density[order[sc.lanes[g + t]].second] = acc[t];
      }
    }
  });
}

SurfelInputs surfel_inputs(const SplatPoints& P) {
  const std::size_t n = P.count;
  SurfelInputs in;
  in.radius.resize(n);
  in.weight.resize(n);
  const bool scaled = P.radius.empty() && P.radius_scale.size() == n;
  estimate_surfel_radii(P, in.radius.data(), in.weight.data(), P.radius.empty() ? nullptr : P.radius.data(),
                        scaled ? P.radius_scale.data() : nullptr);
  // Weights 1/D normalised to a mean of 1. The point itself counts, so D >= the profile's peak
  // (about 1 - e^-2); a D
  // below that (the neighbour search found no cell for a sparse, lattice-like sample, such as
  // preset d at depth 8, whose every weight was 0 and whose image was background) is the point
  // alone.
  // The per-point passes run in parallel; the sum stays one serial pass in point order (the
  // same double, whatever the thread count).
  const float kSelf = shade::surf4_surfel_profile(0.0f);
  float* const w = in.weight.data();
  float* const r = in.radius.data();
  constexpr std::size_t kGrain = std::size_t{1} << 14;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, kGrain), [&](const tbb::blocked_range<std::size_t>& b) {
    for (std::size_t i = b.begin(); i != b.end(); ++i) {
      const float d = w[i];
      w[i] = 1.0f / (std::isfinite(d) && d >= kSelf ? d : kSelf);
    }
  });
  double sum = 0;
  for (std::size_t i = 0; i < n; ++i) sum += w[i];
  const double to_mean = sum > 0 ? double(n) / sum : 1.0;
  const float* const own = P.radius.empty() ? nullptr : P.radius.data();
  const float* const factor = scaled ? P.radius_scale.data() : nullptr;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, kGrain), [&](const tbb::blocked_range<std::size_t>& b) {
    for (std::size_t i = b.begin(); i != b.end(); ++i) {
      w[i] = static_cast<float>(w[i] * to_mean);
      if (own) r[i] = own[i];
      if (factor) r[i] *= factor[i];
    }
  });
  return in;
}

}  // namespace surf4
