// The last stage of a frame, shared by both backends so that their images agree: from an
// RGBA32F accumulation (alpha counts the points; 0 where none landed) to the output pixels,
// with add's tone map and its automatic exposure, and the one 8-bit quantisation.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>

#include "core/io/image_io.h"
#include "core/render/frame.h"
#include "core/shade/shading.h"

namespace surf4::render {

// Clamp to [0, 1], then round half up to 0..255: what GL's RGBA8 framebuffer stores.
inline uint8_t unorm8(float v) { return static_cast<uint8_t>(static_cast<int>(shade::surf4_clamp01(v) * 255.0f + 0.5f)); }  // NOLINT(bugprone-incorrect-roundings): round half up of a non-negative value, as GL does; lround would change images

// Add's automatic exposure is k = covered / sum over covered pixels of the largest channel.
// The sum is in double; a backend may sum by parts (the splatter sums bands of rows) and add
// the parts, which agrees with one sum to ~1e-16, far inside k's float rounding.
struct ExposureSum {
  double sum = 0.0;
  std::size_t covered = 0;
  ExposureSum& operator+=(const ExposureSum& o) {
    sum += o.sum, covered += o.covered;
    return *this;
  }
};

// The sum over pixels [begin, end) of the RGBA32F accumulation `a`.
inline ExposureSum exposure_sum(const float* a, std::size_t begin, std::size_t end) {
  ExposureSum e;
  for (std::size_t p = begin; p < end; ++p)
    if (a[4 * p + 3] > 0.0f) {
      e.sum += std::max({a[4 * p], a[4 * p + 1], a[4 * p + 2]});
      ++e.covered;
    }
  return e;
}

// Add's k: `exposure` when positive, else automatic from `e` (1 when nothing was covered).
inline float add_exposure(float exposure, const ExposureSum& e) {
  if (exposure > 0.0f) return exposure;
  return (e.covered > 0 && e.sum > 0.0) ? static_cast<float>(e.covered / e.sum) : 1.0f;
}

// Add, max and mean (and over drawn by surfels, which resolves as max: the colour as it lies):
// the accumulation `a` (image.pixels() RGBA32F pixels) into `image` (RGBA8 or RGBA32F),
// tone-mapped for add with k (from add_exposure), divided by its alpha (Σ w) for mean, the
// background where no point landed (alpha 0). Runs in parallel, in the calling task arena.
void resolve_accumulation(const float* a, Composite mode, float k, const std::array<float, 4>& background, Image& image);

// The same for one row y of `image`, from `a` holding that row's image.width RGBA32F pixels
// (the splatter resolves each band of rows from its own buffer while it is in cache). Serial.
void resolve_row(const float* a, int y, Composite mode, float k, const std::array<float, 4>& background, Image& image);

}  // namespace surf4::render
