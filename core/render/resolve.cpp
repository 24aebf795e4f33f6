// The shared resolve: one branch-free loop per variant (add or max, 8-bit or float output),
// so that it vectorises.
#include "core/render/resolve.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cstring>

namespace surf4::render {
namespace {

// Mean into 8 bits, 4 pixels (one vector of 16 floats) at a time: the arithmetic of
// resolve_pixels<false, true, true> below, lane by lane (each pixel's divisor repeated in its 4
// lanes), so the bytes are the same; the pixels past the last multiple of 4 are left to it.
// The scalar loop did not vectorise well on the interleaved channels (a tenth of a 2048² surfel
// frame).
using v16f = float __attribute__((vector_size(64)));
using v16i = int __attribute__((vector_size(64)));
using v16b = uint8_t __attribute__((vector_size(16)));

std::size_t resolve_mean8_by_4(const float* __restrict a, std::size_t begin, std::size_t end, const float* bg,
                               uint8_t* __restrict out8) {
  const v16f background = {bg[0], bg[1], bg[2], bg[3], bg[0], bg[1], bg[2], bg[3],
                           bg[0], bg[1], bg[2], bg[3], bg[0], bg[1], bg[2], bg[3]};
  constexpr v16i alpha_of = {3, 3, 3, 3, 7, 7, 7, 7, 11, 11, 11, 11, 15, 15, 15, 15};
  constexpr v16i is_alpha = {0, 0, 0, -1, 0, 0, 0, -1, 0, 0, 0, -1, 0, 0, 0, -1};
  const v16f one = v16f{} + 1.0f, zero = v16f{};
  std::size_t p = begin;
  for (; p + 4 <= end; p += 4) {
    v16f x;
    std::memcpy(&x, a + 4 * p, sizeof x);
    const v16f alpha = __builtin_shuffle(x, alpha_of);
    const v16i covered = alpha > 0.0f;
    const v16f inv = one / (covered ? alpha : one);
    const v16f v = is_alpha ? one : x * inv;
    const v16f o = covered ? v : background;
    // unorm8: clamp to [0, 1] (NaN to 0), then round half up.
    const v16f lo = o > 0.0f ? o : zero;
    const v16f c = lo < 1.0f ? lo : one;
    const v16i q = __builtin_convertvector(c * 255.0f + 0.5f, v16i);
    const v16b bytes = __builtin_convertvector(q, v16b);
    std::memcpy(out8 + 4 * p, &bytes, sizeof bytes);
  }
  return p;
}

template <bool kAdd, bool k8, bool kMean = false>
void resolve_pixels(const float* __restrict a, std::size_t begin, std::size_t end, float k2, const float* bg,
                    uint8_t* __restrict out8, float* __restrict outf) {
  // a, out8 and outf are indexed alike: callers offset them to resolve a band's own buffer.
  const float bg0 = bg[0], bg1 = bg[1], bg2 = bg[2], bg3 = bg[3];
  for (std::size_t p = begin; p < end; ++p) {
    const bool covered = a[4 * p + 3] > 0.0f;
    float v[3] = {a[4 * p], a[4 * p + 1], a[4 * p + 2]};
    if constexpr (kAdd)
      for (float& x : v) x = 1.0f - shade::surf4_exp2_nonpositive(-k2 * x);
    if constexpr (kMean) {
      // Σ w·colour / Σ w; the divisor is 1 where nothing landed (the background is chosen then).
      const float inv = 1.0f / shade::surf4_select(1.0f, a[4 * p + 3], covered);
      for (float& x : v) x = x * inv;
    }
    const float o[4] = {shade::surf4_select(bg0, v[0], covered), shade::surf4_select(bg1, v[1], covered),
                        shade::surf4_select(bg2, v[2], covered), shade::surf4_select(bg3, 1.0f, covered)};
    for (int c = 0; c < 4; ++c) {
      if constexpr (k8)
        out8[4 * p + c] = unorm8(o[c]);
      else
        outf[4 * p + c] = o[c];
    }
  }
}

void resolve_any(const float* a, std::size_t begin, std::size_t end, Composite mode, float k2, const float* bg,
                 uint8_t* o8, float* of) {
  const bool add = mode == Composite::Add, out8 = o8 != nullptr;
  const bool mean = mode == Composite::Mean;
  if (mean && out8)
    resolve_pixels<false, true, true>(a, resolve_mean8_by_4(a, begin, end, bg, o8), end, k2, bg, o8, of);
  else if (mean)
    resolve_pixels<false, false, true>(a, begin, end, k2, bg, o8, of);
  else if (add && out8)
    resolve_pixels<true, true>(a, begin, end, k2, bg, o8, of);
  else if (add)
    resolve_pixels<true, false>(a, begin, end, k2, bg, o8, of);
  else if (out8)
    resolve_pixels<false, true>(a, begin, end, k2, bg, o8, of);
  else
    resolve_pixels<false, false>(a, begin, end, k2, bg, o8, of);
}

}  // namespace

void resolve_row(const float* a, int y, Composite mode, float k, const std::array<float, 4>& background, Image& image) {
  const std::size_t W = static_cast<std::size_t>(image.width), p0 = static_cast<std::size_t>(y) * W;
  const bool out8 = image.format == Image::Format::RGBA8;
  uint8_t* o8 = out8 ? image.rgba8.data() + 4 * p0 : nullptr;
  float* of = out8 ? nullptr : image.rgbaf.data() + 4 * p0;
  resolve_any(a, 0, W, mode, k * 1.44269504f, background.data(), o8, of);
}

void resolve_accumulation(const float* a, Composite mode, float k, const std::array<float, 4>& background, Image& image) {
  // 1 − exp(−k·v) = 1 − 2^(−k·log2(e)·v), with the shared (vectorisable) exp2.
  const float k2 = k * 1.44269504f;
  const float* bg = background.data();
  const bool out8 = image.format == Image::Format::RGBA8;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, image.pixels(), 1 << 14), [&](const tbb::blocked_range<std::size_t>& r) {
    resolve_any(a, r.begin(), r.end(), mode, k2, bg, out8 ? image.rgba8.data() : nullptr, out8 ? nullptr : image.rgbaf.data());
  });
}

}  // namespace surf4::render
