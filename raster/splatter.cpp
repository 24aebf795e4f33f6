// The splatter's frame: (1) per fixed-size chunk of points, in parallel, a vectorised loop runs
// the shared vertex and fragment code and GL's point rule, then a counting sort files each
// visible point into the chunk's per-band bucket; (2) per band of image rows, in parallel, the
// buckets are replayed chunk by chunk in buffer order. Chunks and bands do not depend on the
// thread count, so every thread count replays every pixel's points in the same (buffer) order:
// `over` and `add` come out exactly as GL draws them, with no atomics, and a band stays in cache.
#include "raster/splatter.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <bit>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "core/geom/bulk_allocator.h"
#include "core/render/resolve.h"
#include "core/render/surfel.h"
#include "core/util/thread_count.h"

namespace surf4 {

using shade::vec2;
using shade::vec4;

namespace {

constexpr std::size_t kChunk = 16384;   // points per chunk: its scratch stays in L2
constexpr uint32_t kHidden = 0xFFFFFFFFu;
constexpr int kKeyBias = 32;            // keys hold x0 + 32, y0 + 32 (x0, y0 >= -15)

using point_rule::first_pixel;
using point_rule::pixel_bias;
using point_rule::snap_256;

inline uint32_t pack_unorm8(vec4 c) {
  auto q = [](float v) { return static_cast<uint32_t>(render::unorm8(v)); };
  return q(c.x) | (q(c.y) << 8) | (q(c.z) << 16) | (q(c.w) << 24);
}

struct Entry8 {
  uint32_t key, rgba;
};
static_assert(sizeof(Entry8) == 8, "Entry8 is built as one little-endian uint64 (key low, colour high)");
struct EntryF {
  uint32_t key;
  float r, g, b;
};

// Per-thread scratch for one chunk: keys and colours of its points in order.
struct Scratch {
  std::vector<uint32_t> key;
  std::vector<uint64_t> packed;  // RGBA8 path: the finished Entry8 (key low, colour high)
  std::vector<float> r, g, b;
  void reserve(bool floats) {
    key.resize(kChunk);
    if (floats) {
      r.resize(kChunk), g.resize(kChunk), b.resize(kChunk);
    } else {
      packed.resize(kChunk);
    }
  }
};

// The colormap as one table per channel of neighbouring entries, (g[i], g[min(i + 1, 255)]) in
// one 64-bit word: surf4_colormap's two fetches of a channel are then one gather of 8-byte
// words, half the gathered elements of one gather per fetch (its cost: a point set's first
// frame computes a colour for every point).
struct ColourPairs {
  uint64_t channel[3][256];
  explicit ColourPairs(const float* table) {
    for (int c = 0; c < 3; ++c)
      for (int i = 0; i < 256; ++i) {
        uint32_t lo, hi;
        std::memcpy(&lo, &table[4 * i + c], 4);
        std::memcpy(&hi, &table[4 * std::min(i + 1, 255) + c], 4);
        channel[c][i] = lo | (static_cast<uint64_t>(hi) << 32);
      }
  }
};

// c0 + (c1 − c0)·f, surf4_colormap's blend, of a channel's pair of entries.
inline float blend_pair(uint64_t pair, float f) {
  const float c0 = std::bit_cast<float>(static_cast<uint32_t>(pair));
  const float c1 = std::bit_cast<float>(static_cast<uint32_t>(pair >> 32));
  return c0 + (c1 - c0) * f;
}

// T(p) = g(t) of points i in [begin, end), into r, g, b at i - begin.
inline void compute_colours(const float* __restrict t, const shade::Surf4Shading& sh, const float* table,
                            const ColourPairs& pairs, std::size_t begin, std::size_t end, float* __restrict r,
                            float* __restrict g, float* __restrict b) {
  // surf4_point_colour computes both colourings and selects one by the uniform; here the
  // uniform picks the loop, and each loop computes only what is selected (the same values).
  if (sh.domain_colouring > 0.5f) {
#pragma GCC ivdep
    for (std::size_t i = begin; i < end; ++i) {
      const vec4 c = shade::surf4_domain_colour(t[i], sh.domain_colouring - 1.0f, table);
      r[i - begin] = c.x, g[i - begin] = c.y, b[i - begin] = c.z;
    }
    return;
  }
  // surf4_colormap's arithmetic, its fetches from the pairs (the same values bit for bit).
  const float lo = sh.range_lo, scale = sh.range_scale;
  const uint64_t* __restrict pr = pairs.channel[0];
  const uint64_t* __restrict pg = pairs.channel[1];
  const uint64_t* __restrict pb = pairs.channel[2];
#pragma GCC ivdep
  for (std::size_t i = begin; i < end; ++i) {
    const float u = shade::surf4_clamp01((t[i] - lo) * scale);
    const float x = u * 255.0f;
    const int i0 = static_cast<int>(x);
    const float f = x - static_cast<float>(i0);
    r[i - begin] = blend_pair(pr[i0], f);
    g[i - begin] = blend_pair(pg[i0], f);
    b[i - begin] = blend_pair(pb[i0], f);
  }
}

// T(p) = g(t) of every point: view-independent, so kept per colormap and range once a point set
// is drawn a second time (r, g, b: planes of one value per point). A point set's first frame
// computes them chunk by chunk instead (r == nullptr): a one-shot render then needs no planes
// (20 MB for 1.7 M points) beside the splat planes.
struct BaseColours {
  const float *r = nullptr, *g = nullptr, *b = nullptr;
  const float* t = nullptr;  // for the chunks: the transfer values, shading and colormap
  shade::Surf4Shading sh{};
  const float* table = nullptr;
  const ColourPairs* pairs = nullptr;  // of `table`

  // The colours of points [begin, begin + n) (n <= kChunk), as arrays indexed from 0.
  void chunk(std::size_t begin, std::size_t n, const float*& cr, const float*& cg, const float*& cb) const {
    if (r) {
      cr = r + begin, cg = g + begin, cb = b + begin;
      return;
    }
    thread_local std::vector<float> sr, sg, sb;
    sr.resize(kChunk), sg.resize(kChunk), sb.resize(kChunk);
    compute_colours(t, sh, table, *pairs, begin, begin + n, sr.data(), sg.data(), sb.data());
    cr = sr.data(), cg = sg.data(), cb = sb.data();
  }
};

// The vectorised loop: window position, GL's point rule, visibility, shading. kFloat selects
// float colours (add, max, float output) over packed RGBA8.
template <bool kFloat>
[[gnu::noinline]] void shade_chunk(const SplatPoints& P, const BaseColours& base, std::size_t begin, std::size_t n,
                                   const FrameUniforms& U, int point_size, Scratch& out) {
  const shade::Surf4View view = U.view;
  const shade::Surf4Shading sh = U.shading;
  const vec2 half(0.5f * static_cast<float>(U.width), 0.5f * static_cast<float>(U.height));
  const int W = U.width, H = U.height, s = point_size, bias = pixel_bias(point_size);
  const float* __restrict px = P.px.data() + begin;
  const float* __restrict py = P.py.data() + begin;
  const float* __restrict pz = P.pz.data() + begin;
  const float* __restrict pw = P.pw.data() + begin;
  const float* __restrict ax = P.ax.data() + begin;
  const float* __restrict ay = P.ay.data() + begin;
  const float* __restrict az = P.az.data() + begin;
  const float* __restrict aw = P.aw.data() + begin;
  const float* __restrict bx = P.bx.data() + begin;
  const float* __restrict by = P.by.data() + begin;
  const float* __restrict bz = P.bz.data() + begin;
  const float* __restrict bw = P.bw.data() + begin;
  const float *cr0, *cg0, *cb0;
  base.chunk(begin, n, cr0, cg0, cb0);
  const float* __restrict cr = cr0;
  const float* __restrict cg = cg0;
  const float* __restrict cb = cb0;
  const float* __restrict dv = P.d.data() + begin;
  uint32_t* __restrict key = out.key.data();
  uint64_t* __restrict packed = kFloat ? nullptr : out.packed.data();
  float* __restrict rr = kFloat ? out.r.data() : nullptr;
  float* __restrict gg = kFloat ? out.g.data() : nullptr;
  float* __restrict bb = kFloat ? out.b.data() : nullptr;
  // The outputs are this thread's scratch, never the inputs: no runtime alias checks needed.
#pragma GCC ivdep
  for (std::size_t k = 0; k < n; ++k) {
    const vec2 ndc = shade::surf4_ndc(vec4(px[k], py[k], pz[k], pw[k]), view);
    // GL clips a point by its centre against the clip volume; NaN fails too.
    // Non-short-circuit &: all four comparisons are made, so the loop has no branches.
    const bool inside = (ndc.x >= -1.0f) & (ndc.x <= 1.0f) & (ndc.y >= -1.0f) & (ndc.y <= 1.0f);
    const vec2 win = shade::surf4_window(
        vec2(shade::surf4_select(0.0f, ndc.x, inside), shade::surf4_select(0.0f, ndc.y, inside)), half);
    const int x0 = first_pixel(snap_256(win.x), bias);
    const int y0 = first_pixel(snap_256(win.y), bias);
    const bool visible = inside & (x0 < W) & (x0 + s > 0) & (y0 < H) & (y0 + s > 0);
    // Hidden points get all bits set (kHidden), by a mask rather than a branch.
    const uint32_t hidden_mask = static_cast<uint32_t>(-static_cast<int>(!visible));
    const uint32_t kk = ((static_cast<uint32_t>(y0 + kKeyBias) << 16) | static_cast<uint32_t>(x0 + kKeyBias)) | hidden_mask;
    key[k] = kk;
    const vec4 c = shade::surf4_shade_base(vec4(ax[k], ay[k], az[k], aw[k]), vec4(bx[k], by[k], bz[k], bw[k]),
                                           vec4(cr[k], cg[k], cb[k], 1.0f), dv[k], sh);
    if constexpr (kFloat) {
      rr[k] = c.x;
      gg[k] = c.y;
      bb[k] = c.z;
    } else {
      packed[k] = static_cast<uint64_t>(kk) | (static_cast<uint64_t>(pack_unorm8(c)) << 32);
    }
  }
}

inline int key_x(uint32_t key) { return static_cast<int>(key & 0xFFFFu) - kKeyBias; }
inline int key_y(uint32_t key) { return static_cast<int>(key >> 16) - kKeyBias; }

// Bands of 2^shift image rows, at least 16 so a point (<= 16 rows) touches at most two.
struct Bands {
  int shift = 5, count = 1, height = 0;
  int lo(int b) const { return b << shift; }
  int hi(int b) const { return std::min(height, (b + 1) << shift); }
};

Bands make_bands(int width, int height, std::size_t bytes_per_pixel, std::size_t target = 128 * 1024) {
  Bands bands;
  bands.height = height;
  // About `target` bytes of pixels per band (128 KiB: replaying a band stays in L2).
  int shift = 4;
  while (shift < 12 && (static_cast<std::size_t>(width) * bytes_per_pixel << (shift + 1)) <= target) ++shift;
  bands.shift = shift;
  bands.count = (height + (1 << shift) - 1) >> shift;
  return bands;
}

// Counting sort of one chunk's visible points into its per-band buckets, in point order.
// offsets[b]..offsets[b+1] delimit band b's bucket in `out` (bands.count + 2 offsets: the last
// bucket collects hidden points, so size-1 points sort without a branch). Returns the visible count.
template <typename Entry, typename MakeEntry>
std::size_t bucket_chunk(const Scratch& sc, std::size_t n, int point_size, const Bands& bands, uint32_t* offsets,
                         Entry* out, MakeEntry make_entry) {
  const int nb = bands.count;
  std::fill(offsets, offsets + nb + 2, 0u);
  uint32_t* count = offsets + 1;
  const uint32_t* key = sc.key.data();
  if (point_size == 1) {
    // One band per point: y0 >> shift, and kHidden's huge y0 clamps to the hidden bucket nb.
    auto band_of = [&](uint32_t k) {
      return std::min(static_cast<uint32_t>(key_y(k)) >> bands.shift, static_cast<uint32_t>(nb));
    };
    // Four interleaved histograms: consecutive points usually share a band (the sampler's
    // order is spatially coherent), and one counter would serialise on store forwarding.
    uint32_t sub[4][1026] = {};
    std::size_t k = 0;
    for (; k + 4 <= n; k += 4)
      for (int j = 0; j < 4; ++j) ++sub[j][band_of(key[k + j])];
    for (; k < n; ++k) ++sub[0][band_of(key[k])];
    for (int b = 0; b <= nb; ++b) count[b] = sub[0][b] + sub[1][b] + sub[2][b] + sub[3][b];
    for (int b = 0; b <= nb; ++b) offsets[b + 1] += offsets[b];
    uint32_t cursor[1026];
    std::copy(offsets, offsets + nb + 1, cursor);
    // The current band's cursor stays in a register while the band repeats.
    uint32_t band = n ? band_of(key[0]) : 0, at = cursor[band];
    for (k = 0; k < n; ++k) {
      const uint32_t b = band_of(key[k]);
      if (b != band) {
        cursor[band] = at;
        band = b;
        at = cursor[b];
      }
      out[at++] = make_entry(key[k], k);
    }
    return offsets[nb];
  }
  // Larger points may straddle two bands (never more: bands have >= 16 rows).
  const int s = point_size, H = bands.height;
  auto band_span = [&](uint32_t k, int& b0, int& b1) {
    const int y0 = key_y(k);
    b0 = std::max(y0, 0) >> bands.shift;
    b1 = (std::min(y0 + s, H) - 1) >> bands.shift;
  };
  std::size_t visible = 0;
  for (std::size_t k = 0; k < n; ++k) {
    if (key[k] == kHidden) continue;
    ++visible;
    int b0, b1;
    band_span(key[k], b0, b1);
    ++count[b0];
    if (b1 != b0) ++count[b1];
  }
  for (int b = 0; b <= nb; ++b) offsets[b + 1] += offsets[b];
  uint32_t cursor[1026];
  std::copy(offsets, offsets + nb + 1, cursor);
  for (std::size_t k = 0; k < n; ++k) {
    if (key[k] == kHidden) continue;
    int b0, b1;
    band_span(key[k], b0, b1);
    const Entry e = make_entry(key[k], k);
    out[cursor[b0]++] = e;
    if (b1 != b0) out[cursor[b1]++] = e;
  }
  return visible;
}

// Calls write(pixel_index) for each pixel of the s×s block of `key` inside rows [row_lo, row_hi).
template <typename Write>
inline void for_block(uint32_t key, int s, int W, int row_lo, int row_hi, Write write) {
  const int x0 = key_x(key), y0 = key_y(key);
  const int xa = std::max(x0, 0), xb = std::min(x0 + s, W);
  const int ya = std::max(y0, row_lo), yb = std::min(y0 + s, row_hi);
  for (int y = ya; y < yb; ++y)
    for (int x = xa; x < xb; ++x) write(static_cast<std::size_t>(y) * W + x);
}


// ---- Surfels (docs/DESIGN.md §5, "Surfels").

// One surfel as the band replay reads it: window centre, conic (a, 2b, c), colour and its pixel
// box (inclusive, clipped to the image).
struct SurfelEntry {
  float cx, cy, a, b2, c, area, r, g, b;
  int x0, x1, y0, y1;
};

// Arrays whose resize leaves new elements uninitialised (BulkAllocator): every element is
// written before it is read, and zero-filling them (about 80 MB for 1.7 M surfels) cost more
// than a frame.
template <typename T>
using BulkVector = std::vector<T, BulkAllocator<T>>;

// A chunk's slice of one array of the frame's surfel store.
template <typename T>
struct Slice {
  T* p = nullptr;
  T* data() { return p; }
  const T* data() const { return p; }
};

// One chunk's surfels (SurfelEntry's fields, one array each, in point order; a hidden point has
// an empty box, x0 > x1) and its per-band buckets of 2-byte indices into them. They live for the
// frame: the buckets file each surfel once per band it touches as an index, not as a copy. The
// arrays are slices of one store for every chunk (Impl::surfel_store, bind()): one huge-page
// block instead of thirteen small heaps per chunk, whose 4 KiB pages (about 19 000 for 1.7 M
// surfels) a one-shot render's first frame faulted in one by one.
struct SurfelChunk {
  Slice<float> cx, cy, a, b2, c, area, r, g, b;
  Slice<int16_t> x0, x1, y0, y1;
  BulkVector<uint16_t> index;
  static_assert(kChunk <= 65536, "bucket indices are 16 bits");
  static constexpr std::size_t kBytes = kChunk * (9 * sizeof(float) + 4 * sizeof(int16_t));
  // Points the arrays at `store`, kBytes of it (64-byte aligned: kChunk is a multiple of 32).
  // Field j's array starts at float_offset(j) (cx, cy, a, b2, c, area, r, g, b) or
  // int16_offset(j) (x0, x1, y0, y1) bytes into the slice: the replay reads them so.
  static constexpr std::size_t float_offset(int j) { return static_cast<std::size_t>(j) * kChunk * sizeof(float); }
  static constexpr std::size_t int16_offset(int j) {
    return float_offset(9) + static_cast<std::size_t>(j) * kChunk * sizeof(int16_t);
  }
  const char* store = nullptr;
  void bind(char* slice) {
    store = slice;
    int j = 0;
    for (auto* v : {&cx, &cy, &a, &b2, &c, &area, &r, &g, &b}) v->p = reinterpret_cast<float*>(slice + float_offset(j++));
    j = 0;
    for (auto* v : {&x0, &x1, &y0, &y1}) v->p = reinterpret_cast<int16_t*>(slice + int16_offset(j++));
  }
};

// The surfel version of shade_chunk: the shared footprint (surf4_surfel_covariance, _conic) and
// shading per point, and the pixel box that holds every pixel the weight can reach (a box
// from 2√V per axis, widened by a hair so that rounding never drops a pixel the weight covers;
// coverage itself is decided per pixel by surf4_surfel_weight, as in GL).
[[gnu::noinline]] void shade_surfel_chunk(const SplatPoints& P, const BaseColours& base, const float* radius,
                                          const float* weight, std::size_t begin, std::size_t n,
                                          const FrameUniforms& U, float scale, SurfelChunk& out) {
  const shade::Surf4View view = U.view;
  const shade::Surf4Shading sh = U.shading;
  const vec2 half(0.5f * static_cast<float>(U.width), 0.5f * static_cast<float>(U.height));
  const int W = U.width, H = U.height;
  const float* __restrict px = P.px.data() + begin;
  const float* __restrict py = P.py.data() + begin;
  const float* __restrict pz = P.pz.data() + begin;
  const float* __restrict pw = P.pw.data() + begin;
  const float* __restrict ax = P.ax.data() + begin;
  const float* __restrict ay = P.ay.data() + begin;
  const float* __restrict az = P.az.data() + begin;
  const float* __restrict aw = P.aw.data() + begin;
  const float* __restrict bx = P.bx.data() + begin;
  const float* __restrict by = P.by.data() + begin;
  const float* __restrict bz = P.bz.data() + begin;
  const float* __restrict bw = P.bw.data() + begin;
  const float *cr0, *cg0, *cb0;
  base.chunk(begin, n, cr0, cg0, cb0);
  const float* __restrict cr = cr0;
  const float* __restrict cg = cg0;
  const float* __restrict cb = cb0;
  const float* __restrict dv = P.d.data() + begin;
  const float* __restrict rad = radius + begin;
  const float* __restrict wt = weight + begin;
  float* __restrict ocx = out.cx.data();
  float* __restrict ocy = out.cy.data();
  float* __restrict oa = out.a.data();
  float* __restrict ob2 = out.b2.data();
  float* __restrict oc = out.c.data();
  float* __restrict oarea = out.area.data();
  float* __restrict orr = out.r.data();
  float* __restrict og = out.g.data();
  float* __restrict ob = out.b.data();
  int16_t* __restrict ox0 = out.x0.data();
  int16_t* __restrict ox1 = out.x1.data();
  int16_t* __restrict oy0 = out.y0.data();
  int16_t* __restrict oy1 = out.y1.data();
#pragma GCC ivdep
  for (std::size_t k = 0; k < n; ++k) {
    const vec2 ndc = shade::surf4_ndc(vec4(px[k], py[k], pz[k], pw[k]), view);
    const bool inside = (ndc.x >= -1.0f) & (ndc.x <= 1.0f) & (ndc.y >= -1.0f) & (ndc.y <= 1.0f);
    const vec2 win = shade::surf4_window(
        vec2(shade::surf4_select(0.0f, ndc.x, inside), shade::surf4_select(0.0f, ndc.y, inside)), half);
    const vec4 v1(ax[k], ay[k], az[k], aw[k]), v2(bx[k], by[k], bz[k], bw[k]);
    const vec4 cov = shade::surf4_surfel_covariance(v1, v2, scale * rad[k], view, half);
    const vec4 conic = shade::surf4_surfel_conic(cov, wt[k]);
    const float hx = 2.0f * std::sqrt(cov.x) * 1.0001f + 0.01f, hy = 2.0f * std::sqrt(cov.z) * 1.0001f + 0.01f;
    // floor and ceil by truncation of a positive value (std::floor would keep the loop scalar):
    // win ∈ [0, 16384] for visible points and h <= 62, so the operands are positive; the
    // additions round by <= 1/256 px, inside the 0.01 px the box is widened by.
    const int x0 = std::max(16384 - static_cast<int>(16384.0f - (win.x - hx - 0.5f)), 0);
    const int x1 = std::min(std::min(static_cast<int>(16384.0f + (win.x + hx - 0.5f)) - 16384, W - 1), x0 + 127);
    const int y0 = std::max(16384 - static_cast<int>(16384.0f - (win.y - hy - 0.5f)), 0);
    const int y1 = std::min(static_cast<int>(16384.0f + (win.y + hy - 0.5f)) - 16384, H - 1);
    const bool visible = inside & (x0 <= x1) & (y0 <= y1);
    ocx[k] = win.x, ocy[k] = win.y;
    oa[k] = conic.x, ob2[k] = conic.y, oc[k] = conic.z, oarea[k] = conic.w;
    // Boxes lie in [0, 16383]² (the image's pixels); hidden points get an empty box.
    ox0[k] = static_cast<int16_t>(visible ? x0 : 1), ox1[k] = static_cast<int16_t>(visible ? x1 : 0);
    oy0[k] = static_cast<int16_t>(y0), oy1[k] = static_cast<int16_t>(y1);
    const vec4 col = shade::surf4_shade_base(v1, v2, vec4(cr[k], cg[k], cb[k], 1.0f), dv[k], sh);
    orr[k] = col.x, og[k] = col.y, ob[k] = col.z;
  }
}

// Files one chunk's visible surfels into per-band buckets of indices (a surfel goes to every band
// its box touches), in point order. offsets[b]..offsets[b+1] delimit band b in sc.index (the
// hidden surfels fill the bucket past the last band, which nothing replays). Returns the visible
// count. Most surfels touch one band or two: first and last band are filed without a branch, the
// loop over the bands between runs only for a surfel taller than a band (small images).
std::size_t bucket_surfels(SurfelChunk& sc, std::size_t n, const Bands& bands, uint32_t* offsets) {
  const int nb = bands.count;
  std::fill(offsets, offsets + nb + 2, 0u);
  uint32_t* count = offsets + 1;
  const int16_t *__restrict x0 = sc.x0.data(), *__restrict x1 = sc.x1.data();
  const int16_t *__restrict y0 = sc.y0.data(), *__restrict y1 = sc.y1.data();
  const int shift = bands.shift;
  auto span = [&](std::size_t k, int& b0, int& b1) {
    const bool hidden = x0[k] > x1[k];
    b0 = hidden ? nb : y0[k] >> shift;
    b1 = hidden ? nb : y1[k] >> shift;
  };
  // Four interleaved histograms: consecutive surfels mostly share their bands (the sampler's
  // order is spatially coherent), and one counter would chain them on a store's forwarding.
  uint32_t sub[4][1026] = {};
  auto tally = [&](uint32_t* h, std::size_t k) {
    int b0, b1;
    span(k, b0, b1);
    ++h[b0];
    h[b1] += b1 != b0;
    for (int b = b0 + 1; b < b1; ++b) ++h[b];
  };
  std::size_t k = 0;
  for (; k + 4 <= n; k += 4)
    for (int j = 0; j < 4; ++j) tally(sub[j], k + j);
  for (; k < n; ++k) tally(sub[0], k);
  for (int b = 0; b <= nb; ++b) count[b] = sub[0][b] + sub[1][b] + sub[2][b] + sub[3][b];
  for (int b = 0; b <= nb; ++b) offsets[b + 1] += offsets[b];
  sc.index.resize(offsets[nb + 1]);
  uint16_t* __restrict out = sc.index.data();
  uint32_t cursor[1026];
  std::copy(offsets, offsets + nb + 1, cursor);
  for (k = 0; k < n; ++k) {
    int b0, b1;
    span(k, b0, b1);
    // The last band first: where b1 == b0 the second store writes the same slot again.
    out[cursor[b1]] = static_cast<uint16_t>(k);
    cursor[b1] += b1 != b0;
    out[cursor[b0]++] = static_cast<uint16_t>(k);
    for (int b = b0 + 1; b < b1; ++b) out[cursor[b]++] = static_cast<uint16_t>(k);
  }
  return n - (offsets[nb + 1] - offsets[nb]);
}

// Rasterises one surfel into a band's RGBA32F accumulation `band` (rows [row_lo, row_hi) of the
// image, `stride` pixels per row, of which kBandPad columns past the image's right edge are
// scratch): the shared weight at every pixel centre of its box; mean and add sum w·colour and
// w, over writes the colour where w > 0 (the last such point wins), max takes the per-channel
// maximum there. The box is covered by blocks of 16 pixels, 4 columns × 4 rows or 8 × 2, whose
// columns start at a multiple of 4: the 16 weights of a block are one vector, and each row of
// 4 pixels (16 floats, one 64-byte line: `stride` is a multiple of 4) is one aligned vector
// update of the accumulation, which the next surfel's load of the same pixels finds whole in
// the store buffer (an unaligned one did not forward). A block's pixels beyond the box have
// weight 0 (the box holds every pixel the weight reaches), so the arithmetic of every pixel is
// that of a pixel-by-pixel loop, bit for bit (tests/raster/surfel_replay_test.cpp); columns
// beyond the image land in the scratch columns, and rows outside the band are skipped.
constexpr int kBandPad = 8;

using v16f = float __attribute__((vector_size(64)));
using v16i = int __attribute__((vector_size(64)));

inline v16f load16(const float* p) {
  v16f v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline void store16(float* p, v16f v) { std::memcpy(p, &v, sizeof v); }

// Lane i of a block of kNX columns: its pixel's offset from the block's corner, plus ½ (the
// pixel centre).
template <int kNX, std::size_t... kI>
constexpr v16f centres_x(std::index_sequence<kI...>) {
  return v16f{(static_cast<float>(static_cast<int>(kI) % kNX) + 0.5f)...};
}
template <int kNX, std::size_t... kI>
constexpr v16f centres_y(std::index_sequence<kI...>) {
  return v16f{(static_cast<float>(static_cast<int>(kI) / kNX) + 0.5f)...};
}
template <int kNX>
constexpr v16f kCentreX = centres_x<kNX>(std::make_index_sequence<16>{});
template <int kNX>
constexpr v16f kCentreY = centres_y<kNX>(std::make_index_sequence<16>{});

template <Composite kMode>
inline void update_pixels(float* __restrict p, v16f wp, v16f colour) {
  const v16f old = load16(p);
  if constexpr (kMode == Composite::Mean || kMode == Composite::Add) {
    store16(p, old + wp * colour);
  } else if constexpr (kMode == Composite::Over) {
    store16(p, wp > 0.0f ? colour : old);
  } else {
    store16(p, wp > 0.0f ? (old < colour ? colour : old) : old);
  }
}

template <Composite kMode, int kNX>
inline void raster_block(const SurfelEntry& e, const vec4& conic, v16f colour, int bx, int by, int ya, int yb,
                         float* __restrict band, int row_lo, std::size_t stride) {
  constexpr int kNR = 16 / kNX;
  // Pixel centres as float(bx) + (i mod kNX + ½): integers and halves below 2²² are exact in
  // float, so these are the very values float(bx + i mod kNX) + ½ of a pixel-by-pixel loop.
  const v16f dxv = (static_cast<float>(bx) + kCentreX<kNX>) - e.cx;
  const v16f dyv = (static_cast<float>(by) + kCentreY<kNX>) - e.cy;
  alignas(64) float w[16];
#pragma GCC ivdep
  for (int i = 0; i < 16; ++i) w[i] = shade::surf4_surfel_weight(vec2(dxv[i], dyv[i]), conic);
  const v16f wv = load16(w);
  const int r0 = std::max(0, ya - by), r1 = std::min(kNR, yb - by);
  float* p = band + 4 * (static_cast<std::size_t>(by - row_lo) * stride + bx);
  // Rows and column groups unrolled, so that every lane spread is a constant permutation.
#pragma GCC unroll 8
  for (int r = 0; r < kNR; ++r) {
    if (r < r0 || r >= r1) continue;
#pragma GCC unroll 2
    for (int h = 0; h < kNX / 4; ++h) {
      const int g = 4 * (r * (kNX / 4) + h);  // the block's lanes of these 4 pixels
      const v16i spread = {g, g, g, g, g + 1, g + 1, g + 1, g + 1, g + 2, g + 2, g + 2, g + 2, g + 3, g + 3, g + 3, g + 3};
      update_pixels<kMode>(p + 4 * static_cast<std::size_t>(r) * stride + 16 * h, __builtin_shuffle(wv, spread), colour);
    }
  }
}

// The paths below update whole blocks or pairs of rows without a branch per row: the rows of the
// last one past the box (yb and below) get weight 0 and are loaded and stored unchanged, which
// is why the band buffer has kBandTail scratch rows past its last (3 would do).
constexpr int kBandTail = 6;

// A box of 9 to 16 columns (3 or 4 column groups of 4, most footprints at 2048²): one row at a
// time, its 16 weights one vector (kCentreX<16>: lane i is column xs + i), each of its kG groups
// one update. Exactly the box's rows: no row past the box is updated (4 × 4 blocks update up to
// 3 idle rows per column group and compute their weights).
template <Composite kMode, int kG>
inline void raster_rows(const SurfelEntry& e, const vec4& conic, v16f colour, int xs, int ya, int yb,
                        float* __restrict band, int row_lo, std::size_t stride) {
  const v16f dxv = (static_cast<float>(xs) + kCentreX<16>) - e.cx;
  float* p = band + 4 * (static_cast<std::size_t>(ya - row_lo) * stride + xs);
  for (int y = ya; y < yb; ++y, p += 4 * stride) {
    const v16f dyv = (static_cast<float>(y) + kCentreY<16>) - e.cy;
    alignas(64) float w[16];
#pragma GCC ivdep
    for (int i = 0; i < 16; ++i) w[i] = shade::surf4_surfel_weight(vec2(dxv[i], dyv[i]), conic);
    const v16f wv = load16(w);
#pragma GCC unroll 4
    for (int g = 0; g < kG; ++g) {
      const int l = 4 * g;
      const v16i spread = {l, l, l, l, l + 1, l + 1, l + 1, l + 1, l + 2, l + 2, l + 2, l + 2, l + 3, l + 3, l + 3, l + 3};
      update_pixels<kMode>(p + 16 * g, __builtin_shuffle(wv, spread), colour);
    }
  }
}

// A box within 8 columns from a multiple of 4: 8 × 2 blocks down its rows (one vector of weights
// per pair of rows), the row past an odd box weighing 0 (a band tail row at the band's end).
template <Composite kMode>
inline void raster_pairs(const SurfelEntry& e, const vec4& conic, v16f colour, int xs, int ya, int yb,
                         float* __restrict band, int row_lo, std::size_t stride) {
  const v16f dxv = (static_cast<float>(xs) + kCentreX<8>) - e.cx;
  constexpr v16i row_of_lane = {0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 1, 1, 1, 1};
  float* p = band + 4 * (static_cast<std::size_t>(ya - row_lo) * stride + xs);
  for (int by = ya; by < yb; by += 2, p += 8 * stride) {
    const v16f dyv = (static_cast<float>(by) + kCentreY<8>) - e.cy;
    alignas(64) float w[16];
#pragma GCC ivdep
    for (int i = 0; i < 16; ++i) w[i] = shade::surf4_surfel_weight(vec2(dxv[i], dyv[i]), conic);
    const v16f wv = by + row_of_lane < yb ? load16(w) : v16f{};
#pragma GCC unroll 2
    for (int r = 0; r < 2; ++r) {
#pragma GCC unroll 2
      for (int h = 0; h < 2; ++h) {
        const int g = 4 * (2 * r + h);
        const v16i spread = {g, g, g, g, g + 1, g + 1, g + 1, g + 1, g + 2, g + 2, g + 2, g + 2, g + 3, g + 3, g + 3, g + 3};
        update_pixels<kMode>(p + 4 * static_cast<std::size_t>(r) * stride + 16 * h, __builtin_shuffle(wv, spread), colour);
      }
    }
  }
}

template <Composite kMode>
inline void raster_surfel(const SurfelEntry& e, int row_lo, int row_hi, float* __restrict band, std::size_t stride) {
  const vec4 conic(e.a, e.b2, e.c, e.area);
  const v16f colour = {e.r, e.g, e.b, 1.0f, e.r, e.g, e.b, 1.0f, e.r, e.g, e.b, 1.0f, e.r, e.g, e.b, 1.0f};
  const int ya = std::max<int>(e.y0, row_lo), yb = std::min<int>(e.y1 + 1, row_hi);
  const int xs = e.x0 & ~3;
  const int nx = e.x1 - xs + 1, ny = yb - ya;
  if (ny <= 0) return;
  if (nx <= 4 && ny <= 4) return raster_block<kMode, 4>(e, conic, colour, xs, ya, ya, yb, band, row_lo, stride);
  if (nx <= 8) return raster_pairs<kMode>(e, conic, colour, xs, ya, yb, band, row_lo, stride);
  switch ((nx + 3) >> 2) {
    case 3: return raster_rows<kMode, 3>(e, conic, colour, xs, ya, yb, band, row_lo, stride);
    case 4: return raster_rows<kMode, 4>(e, conic, colour, xs, ya, yb, band, row_lo, stride);
    default: break;
  }
  // Larger boxes: the box's rows inside the band, tiled by 4 × 4 or 8 × 2 blocks, whichever
  // needs fewer.
  if (((ny + 3) >> 2) * ((nx + 3) >> 2) <= ((ny + 1) >> 1) * ((nx + 7) >> 3)) {
    for (int by = ya; by < yb; by += 4)
      for (int bx = xs; bx <= e.x1; bx += 4) raster_block<kMode, 4>(e, conic, colour, bx, by, ya, yb, band, row_lo, stride);
  } else {
    for (int by = ya; by < yb; by += 2)
      for (int bx = xs; bx <= e.x1; bx += 8) raster_block<kMode, 8>(e, conic, colour, bx, by, ya, yb, band, row_lo, stride);
  }
}
// One chunk's bucket entries [k0, k1) for a band, in order. The thirteen arrays are read from
// one pointer, the chunk's slice of the store, at constant offsets (SurfelChunk::bind's layout):
// with a pointer per array they did not all stay in registers beside the raster's, and their
// reloads from the stack took an eighth of the replay at 2048².
template <Composite kMode>
[[gnu::noinline]] void replay_bucket(const SurfelChunk& ch, uint32_t k0, uint32_t k1, int row_lo, int row_hi,
                                     float* __restrict band, std::size_t stride) {
  const uint16_t* __restrict index = ch.index.data();
  const char* __restrict store = ch.store;
  auto f = [store](int field, uint32_t i) {
    float v;
    std::memcpy(&v, store + SurfelChunk::float_offset(field) + sizeof(float) * i, sizeof v);
    return v;
  };
  auto s16 = [store](int field, uint32_t i) {
    int16_t v;
    std::memcpy(&v, store + SurfelChunk::int16_offset(field) + sizeof(int16_t) * i, sizeof v);
    return v;
  };
  for (uint32_t k = k0; k < k1; ++k) {
    const uint32_t i = index[k];
    const SurfelEntry e{f(0, i), f(1, i), f(2, i), f(3, i), f(4, i), f(5, i), f(6, i), f(7, i), f(8, i),
                        s16(0, i), s16(1, i), s16(2, i), s16(3, i)};
    raster_surfel<kMode>(e, row_lo, row_hi, band, stride);
  }
}
}  // namespace

struct Splatter::Impl {
  explicit Impl(int threads)
      : arena(clamp_thread_count(threads) > 0 ? clamp_thread_count(threads) : tbb::task_arena::automatic) {}
  tbb::task_arena arena;
  BigArray<Entry8> entries8;
  BigArray<EntryF> entriesf;
  std::vector<uint32_t> offsets;  // per chunk: bands.count + 1
  std::vector<std::size_t> visible;
  BigArray<float> accum;          // RGBA32F accumulation of the whole image for add
  BigArray<float> cr, cg, cb;     // T(p) per point for colour_key (from a second frame on)
  struct ColourKey {
    uint64_t points = 0;
    const float* colormap = nullptr;
    float range_lo = 0, range_scale = 0, domain_colouring = 0;
    bool operator==(const ColourKey&) const = default;
  } colour_key, colour_seen;  // the planes' key; the previous frame's
  std::vector<render::ExposureSum> band_exposure;  // add's automatic exposure, per band
  const SplatPoints* uploaded = nullptr;           // Renderer::upload's points (the caller's)
  // Surfels: per-chunk buckets, and the estimated radii of the last point set without its own.
  std::vector<SurfelChunk> surfels;
  BigArray<char> surfel_store;  // every chunk's surfel arrays (SurfelChunk::bind)
  SurfelInputs surfel;          // radii and weights of the point set surfel_points
  uint64_t surfel_points = 0;   // its SplatPoints::id (0: none)

  double ms_surfel_inputs = 0;  // of the last surfel frame
  void render_surfels(const SplatPoints& P, const FrameUniforms& U, const SplatSettings& settings, Image& image,
                      const BaseColours& base, std::size_t* drawn);
};

void Splatter::Impl::render_surfels(const SplatPoints& P, const FrameUniforms& U, const SplatSettings& settings,
                                    Image& image, const BaseColours& base, std::size_t* drawn) {
  const int W = U.width, H = U.height;
  const Composite mode = settings.composite;
  const std::size_t n = P.count;
  const std::size_t chunks = (n + kChunk - 1) / kChunk;
  // Surfels span several rows, and one that straddles two bands is drawn in both: taller bands
  // (about 1 MiB of band buffer, L2's size; measured faster than 256 or 512 KiB) draw fewer twice.
  Bands bands = make_bands(W, H, 16, 1024 * 1024);
  // At least 8 bands where the image has 8 × 16 rows, so that small images still keep every
  // thread busy (a 256² image would otherwise be one band).
  while (bands.shift > 4 && (H >> bands.shift) < 8) --bands.shift;
  bands.count = (H + (1 << bands.shift) - 1) >> bands.shift;
  const std::size_t stride_offsets = static_cast<std::size_t>(bands.count) + 2;
  offsets.assign(chunks * stride_offsets, 0);
  visible.assign(chunks, 0);
  if (surfels.size() < chunks) surfels.resize(chunks);
  surfel_store.allocate(chunks * SurfelChunk::kBytes);
  for (std::size_t c = 0; c < chunks; ++c) surfels[c].bind(surfel_store.data() + c * SurfelChunk::kBytes);
  if (mode == Composite::Add) accum.allocate(4 * image.pixels());
  // Radii and weights (core/render/surfel.h), once per point set.
  ms_surfel_inputs = 0;
  if (surfel_points != P.id || P.id == 0 || surfel.radius.size() != n) {
    const auto t0 = std::chrono::steady_clock::now();
    arena.execute([&] { surfel = surfel_inputs(P); });
    surfel_points = P.id;
    ms_surfel_inputs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  }
  const float* radii = surfel.radius.data();
  const float* weights = surfel.weight.data();
  const auto bg = settings.background;
  const float scale = settings.surfel_scale;
  arena.execute([&] {
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, chunks, 1),
        [&](const tbb::blocked_range<std::size_t>& range) {
          for (std::size_t c = range.begin(); c != range.end(); ++c) {
            const std::size_t begin = c * kChunk, count = std::min(kChunk, n - begin);
            shade_surfel_chunk(P, base, radii, weights, begin, count, U, scale, surfels[c]);
            visible[c] = bucket_surfels(surfels[c], count, bands, offsets.data() + c * stride_offsets);
          }
        },
        tbb::simple_partitioner());
    // (2) Per band of rows, in parallel: its surfels chunk by chunk, in point order, into the
    // thread's band buffer (in cache), then resolved into the image's rows; add first collects
    // every band (its exposure is the whole image's) and resolves at the end.
    if (mode == Composite::Add) band_exposure.assign(bands.count, render::ExposureSum{});
    const std::size_t stride = (static_cast<std::size_t>(W) + kBandPad + 3) & ~std::size_t{3};
    tbb::parallel_for(
        tbb::blocked_range<int>(0, bands.count, 1),
        [&](const tbb::blocked_range<int>& range) {
          thread_local BigArray<float> local;
          local.allocate(4 * stride * ((std::size_t{1} << bands.shift) + kBandTail));
          float* dst = local.data();
          for (int b = range.begin(); b != range.end(); ++b) {
            const int row_lo = bands.lo(b), row_hi = bands.hi(b);
            std::fill(dst, dst + 4 * stride * static_cast<std::size_t>(row_hi - row_lo), 0.0f);
            for (std::size_t c = 0; c < chunks; ++c) {
              const uint32_t* off = offsets.data() + c * stride_offsets;
              const SurfelChunk& ch = surfels[c];
              switch (mode) {
                case Composite::Over: replay_bucket<Composite::Over>(ch, off[b], off[b + 1], row_lo, row_hi, dst, stride); break;
                case Composite::Add: replay_bucket<Composite::Add>(ch, off[b], off[b + 1], row_lo, row_hi, dst, stride); break;
                case Composite::Max: replay_bucket<Composite::Max>(ch, off[b], off[b + 1], row_lo, row_hi, dst, stride); break;
                case Composite::Mean: replay_bucket<Composite::Mean>(ch, off[b], off[b + 1], row_lo, row_hi, dst, stride); break;
              }
            }
            for (int y = row_lo; y < row_hi; ++y) {
              const float* row = dst + 4 * stride * static_cast<std::size_t>(y - row_lo);
              if (mode == Composite::Add)
                std::memcpy(accum.data() + 4 * static_cast<std::size_t>(y) * W, row, 16 * static_cast<std::size_t>(W));
              else
                render::resolve_row(row, y, mode, settings.exposure, bg, image);
            }
            if (mode == Composite::Add)
              band_exposure[b] = render::exposure_sum(accum.data(), static_cast<std::size_t>(row_lo) * W,
                                                      static_cast<std::size_t>(row_hi) * W);
          }
        },
        tbb::simple_partitioner());
    if (mode == Composite::Add) {
      render::ExposureSum exposure;
      for (int b = 0; b < bands.count; ++b) exposure += band_exposure[b];
      render::resolve_accumulation(accum.data(), mode, render::add_exposure(settings.exposure, exposure), bg, image);
    }
  });
  *drawn = 0;
  for (std::size_t v : visible) *drawn += v;
}

Splatter::Splatter(int threads) : impl_(std::make_unique<Impl>(threads)) {}
Splatter::~Splatter() = default;
int Splatter::threads() const { return impl_->arena.max_concurrency(); }

std::string Splatter::description() const { return "raster, " + std::to_string(threads()) + " threads"; }

void Splatter::upload(const SplatPoints& points) { impl_->uploaded = &points; }

void Splatter::draw_into(const FrameUniforms& uniforms, const SplatSettings& settings, Image& image, SplatStats* stats) {
  static const SplatPoints none;
  render_into(impl_->uploaded ? *impl_->uploaded : none, uniforms, settings, image, stats);
}

void Splatter::render_into(const SplatPoints& P, const FrameUniforms& U, const SplatSettings& settings,
                           Image& image, SplatStats* stats) {
  const int W = U.width, H = U.height, s = settings.point_size;
  if (W <= 0 || H <= 0 || W > 16384 || H > 16384)
    throw std::invalid_argument("image size must be 1..16384 on each side");
  if (s < 1 || s > kMaxPointSize) throw std::invalid_argument("point size must be 1..16");
  if (U.colormap == nullptr) throw std::invalid_argument("no colormap");
  Impl& m = *impl_;
  const Composite mode = settings.composite;
  const bool over8 = mode == Composite::Over && settings.format == Image::Format::RGBA8;
  const bool accumulate = mode != Composite::Over;
  const Bands bands = make_bands(W, H, accumulate ? 16 : (over8 ? 4 : 16));
  const std::size_t n = P.count;
  const std::size_t chunks = (n + kChunk - 1) / kChunk;
  // A point lands in at most two bands; a 1-pixel point in one (its hidden points included),
  // and a smaller bucket array is less fresh memory for a one-shot render's frame.
  const std::size_t cap = s == 1 ? kChunk : 2 * kChunk;
  const std::size_t stride = static_cast<std::size_t>(bands.count) + 2;
  m.offsets.assign(chunks * stride, 0);
  m.visible.assign(chunks, 0);
  if (settings.splat == SplatMode::Surfel) {
    if (!(settings.surfel_scale > 0.0f) || !(settings.surfel_scale <= kMaxSurfelScale))
      throw std::invalid_argument("surfel scale must be in (0, 8]");
    if (!P.radius.empty() && P.radius.size() != n) throw std::invalid_argument("surfel radii: one per point expected");
  } else if (over8) {
    m.entries8.allocate(chunks * cap);
  } else {
    m.entriesf.allocate(chunks * cap);
  }

  if (image.width != W || image.height != H || image.format != settings.format) image = Image::make(W, H, settings.format);
  const auto bg = settings.background;
  // Add resolves with the whole image's exposure, so it accumulates the whole image; mean and
  // max resolve each band from the thread's band buffer (in cache, and no fresh 16 bytes a
  // pixel for a one-shot frame).
  const bool whole = mode == Composite::Add;
  if (whole && settings.splat == SplatMode::Point) m.accum.allocate(4 * image.pixels());

  // (0) The points' colours T(p) = g(t): kept as planes from a point set's second frame with
  // one colormap and range on (BaseColours), so a one-shot render computes them per chunk.
  const Impl::ColourKey key{P.id, U.colormap, U.shading.range_lo, U.shading.range_scale, U.shading.domain_colouring};
  BaseColours base;
  const ColourPairs pairs(U.colormap);
  base.t = P.t.data(), base.sh = U.shading, base.table = U.colormap, base.pairs = &pairs;
  const bool kept = P.id != 0 && key == m.colour_key;
  if (!kept && P.id != 0 && key == m.colour_seen) {
    m.cr.allocate(n), m.cg.allocate(n), m.cb.allocate(n);
    m.arena.execute([&] {
      tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, kChunk), [&](const tbb::blocked_range<std::size_t>& r) {
        compute_colours(P.t.data(), U.shading, U.colormap, pairs, r.begin(), r.end(), m.cr.data() + r.begin(),
                        m.cg.data() + r.begin(), m.cb.data() + r.begin());
      });
    });
    m.colour_key = key;
  }
  if (P.id != 0 && key == m.colour_key) base.r = m.cr.data(), base.g = m.cg.data(), base.b = m.cb.data();
  m.colour_seen = key;

  if (settings.splat == SplatMode::Surfel) {
    std::size_t drawn = 0;
    m.render_surfels(P, U, settings, image, base, &drawn);
    if (stats) stats->drawn = drawn, stats->ms_surfel_inputs = m.ms_surfel_inputs;
    return;
  }

  m.arena.execute([&] {
    // (1) Shade and bucket, chunk by chunk.
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, chunks, 1),
        [&](const tbb::blocked_range<std::size_t>& range) {
          thread_local Scratch scratch;
          scratch.reserve(!over8);
          for (std::size_t c = range.begin(); c != range.end(); ++c) {
            const std::size_t begin = c * kChunk, count = std::min(kChunk, n - begin);
            uint32_t* offsets = m.offsets.data() + c * stride;
            if (over8) {
              shade_chunk<false>(P, base, begin, count, U, s, scratch);
              m.visible[c] = bucket_chunk(scratch, count, s, bands, offsets, m.entries8.data() + c * cap,
                                          [&](uint32_t, std::size_t k) {
                                            Entry8 e;
                                            std::memcpy(&e, &scratch.packed[k], sizeof e);
                                            return e;
                                          });
            } else {
              shade_chunk<true>(P, base, begin, count, U, s, scratch);
              m.visible[c] = bucket_chunk(scratch, count, s, bands, offsets, m.entriesf.data() + c * cap,
                                          [&](uint32_t key, std::size_t k) {
                                            return EntryF{key, scratch.r[k], scratch.g[k], scratch.b[k]};
                                          });
            }
          }
        },
        tbb::simple_partitioner());

    // (2) Replay band by band; within a band, chunk by chunk, each bucket in point order.
    if (whole) m.band_exposure.assign(bands.count, render::ExposureSum{});
    tbb::parallel_for(
        tbb::blocked_range<int>(0, bands.count, 1),
        [&](const tbb::blocked_range<int>& range) {
          for (int b = range.begin(); b != range.end(); ++b) {
            const int row_lo = bands.lo(b), row_hi = bands.hi(b);
            const std::size_t p_lo = static_cast<std::size_t>(row_lo) * W, p_hi = static_cast<std::size_t>(row_hi) * W;
            if (over8) {
              uint8_t* img = image.rgba8.data();
              uint8_t bg8[4];
              for (int c = 0; c < 4; ++c)
                bg8[c] = render::unorm8(bg[c]);
              for (std::size_t p = p_lo; p < p_hi; ++p) std::memcpy(img + 4 * p, bg8, 4);
              for (std::size_t c = 0; c < chunks; ++c) {
                const uint32_t* off = m.offsets.data() + c * stride;
                const Entry8* e = m.entries8.data() + c * cap;
                if (s == 1) {
                  for (uint32_t k = off[b]; k < off[b + 1]; ++k) {
                    const std::size_t p = static_cast<std::size_t>(key_y(e[k].key)) * W + key_x(e[k].key);
                    std::memcpy(img + 4 * p, &e[k].rgba, 4);
                  }
                } else {
                  for (uint32_t k = off[b]; k < off[b + 1]; ++k)
                    for_block(e[k].key, s, W, row_lo, row_hi, [&](std::size_t p) { std::memcpy(img + 4 * p, &e[k].rgba, 4); });
                }
              }
            } else {
              // Pixel p's accumulator is dst[4 (p - origin)]: the whole image's (origin 0), or the
              // thread's band buffer, which holds the band's rows only (origin p_lo).
              float* dst = whole ? m.accum.data() : image.rgbaf.data();
              std::size_t origin = 0;
              if (accumulate && !whole) {
                thread_local BigArray<float> local;
                local.allocate(4 * (p_hi - p_lo));
                dst = local.data(), origin = p_lo;
              }
              for (std::size_t p = p_lo; p < p_hi; ++p)
                for (int c = 0; c < 4; ++c) dst[4 * (p - origin) + c] = accumulate ? 0.0f : bg[c];
              for (std::size_t c = 0; c < chunks; ++c) {
                const uint32_t* off = m.offsets.data() + c * stride;
                const EntryF* e = m.entriesf.data() + c * cap;
                for (uint32_t k = off[b]; k < off[b + 1]; ++k) {
                  const EntryF& en = e[k];
                  auto write = [&](std::size_t p) {
                    float* px = dst + 4 * (p - origin);
                    if (mode == Composite::Over) {
                      px[0] = en.r, px[1] = en.g, px[2] = en.b, px[3] = 1.0f;
                    } else if (mode == Composite::Add || mode == Composite::Mean) {
                      px[0] += en.r, px[1] += en.g, px[2] += en.b, px[3] += 1.0f;
                    } else {
                      px[0] = std::max(px[0], en.r), px[1] = std::max(px[1], en.g);
                      px[2] = std::max(px[2], en.b), px[3] = 1.0f;
                    }
                  };
                  if (s == 1)
                    write(static_cast<std::size_t>(key_y(en.key)) * W + key_x(en.key));
                  else
                    for_block(en.key, s, W, row_lo, row_hi, write);
                }
              }
              if (whole) m.band_exposure[b] = render::exposure_sum(dst, p_lo, p_hi);
              else if (accumulate)
                for (int y = row_lo; y < row_hi; ++y)
                  render::resolve_row(dst + 4 * (static_cast<std::size_t>(y) * W - origin), y, mode, settings.exposure, bg,
                                      image);
            }
          }
        },
        tbb::simple_partitioner());

    // (3) Add: resolve the accumulation into the output (tone map, background).
    if (whole) {
      render::ExposureSum exposure;
      for (int b = 0; b < bands.count; ++b) exposure += m.band_exposure[b];
      render::resolve_accumulation(m.accum.data(), mode, render::add_exposure(settings.exposure, exposure), bg, image);
    }
  });

  if (stats) {
    stats->drawn = 0;
    for (std::size_t v : m.visible) stats->drawn += v;
  }
}

}  // namespace surf4
