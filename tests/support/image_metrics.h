// Image quality figures of a splatted render (the surfel issue's definitions), shared by the
// tests and bench/surfel_bench:
//  - the footprint's interior: the covered mask closed by a 7×7 square (dilate, then erode),
//    then eroded by 9×9, so the ragged rim of the projected surface does not count;
//  - hole fraction: the share of interior pixels that no point reaches;
//  - speckle: the mean over the interior of |g − median of g over its 3×3 neighbourhood|, g the
//    grey level 0.299 R + 0.587 G + 0.114 B in 8-bit units (uncovered pixels count with their
//    colour, the background).
// Coverage is read from alpha: render with a background of alpha 0 (covered pixels have alpha 1).
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/io/image_io.h"

namespace surf4::metrics {

struct Quality {
  double hole_fraction = 0;  // holes / interior
  double speckle = 0;        // grey levels
  std::size_t interior = 0, holes = 0, covered = 0;
};

// Max (dilate) or min (erode) of a 0/1 mask over a (2r+1)² square, separably; outside the image
// counts as 0.
inline std::vector<uint8_t> square_filter(const std::vector<uint8_t>& in, int w, int h, int r, bool dilate) {
  std::vector<uint8_t> tmp(in.size()), out(in.size());
  auto at = [&](const std::vector<uint8_t>& m, int x, int y) -> uint8_t {
    return (x < 0 || y < 0 || x >= w || y >= h) ? 0 : m[static_cast<std::size_t>(y) * w + x];
  };
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      uint8_t v = dilate ? 0 : 1;
      for (int d = -r; d <= r; ++d) v = dilate ? std::max(v, at(in, x + d, y)) : std::min(v, at(in, x + d, y));
      tmp[static_cast<std::size_t>(y) * w + x] = v;
    }
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      uint8_t v = dilate ? 0 : 1;
      for (int d = -r; d <= r; ++d) v = dilate ? std::max(v, at(tmp, x, y + d)) : std::min(v, at(tmp, x, y + d));
      out[static_cast<std::size_t>(y) * w + x] = v;
    }
  return out;
}

inline std::vector<uint8_t> covered_mask(const Image& im) {
  std::vector<uint8_t> m(im.pixels());
  for (std::size_t p = 0; p < m.size(); ++p)
    m[p] = im.format == Image::Format::RGBA8 ? im.rgba8[4 * p + 3] > 0 : im.rgbaf[4 * p + 3] > 0.0f;
  return m;
}

inline std::vector<uint8_t> interior_mask(const std::vector<uint8_t>& covered, int w, int h) {
  const auto closed = square_filter(square_filter(covered, w, h, 3, true), w, h, 3, false);
  return square_filter(closed, w, h, 4, false);
}

// `im` must be RGBA8.
inline Quality quality(const Image& im) {
  const int w = im.width, h = im.height;
  const auto cov = covered_mask(im);
  const auto interior = interior_mask(cov, w, h);
  std::vector<float> grey(im.pixels());
  for (std::size_t p = 0; p < grey.size(); ++p)
    grey[p] = 0.299f * im.rgba8[4 * p] + 0.587f * im.rgba8[4 * p + 1] + 0.114f * im.rgba8[4 * p + 2];
  Quality q;
  double speckle = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::size_t p = static_cast<std::size_t>(y) * w + x;
      q.covered += cov[p];
      if (!interior[p]) continue;
      ++q.interior;
      q.holes += !cov[p];
      float nb[9];
      int k = 0;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int xx = std::clamp(x + dx, 0, w - 1), yy = std::clamp(y + dy, 0, h - 1);
          nb[k++] = grey[static_cast<std::size_t>(yy) * w + xx];
        }
      std::nth_element(nb, nb + 4, nb + 9);
      speckle += std::abs(grey[p] - nb[4]);
    }
  q.hole_fraction = q.interior ? double(q.holes) / double(q.interior) : 0.0;
  q.speckle = q.interior ? speckle / double(q.interior) : 0.0;
  return q;
}

// The holes of `im` (as quality() counts them) where S really is: where `fine`, a render of the
// same view at `factor` times the size, covers at least half of the pixel's factor × factor
// block. The 7×7 closing also fills true gaps of the picture narrower than 7 px (a wedge of
// background between two sheets, a notch between a wing and the body), and at small sizes those
// count as holes; a finer render shows whether the surface is there. Returns the count.
inline std::size_t holes_under_surface(const Image& im, const Image& fine, int factor) {
  const int w = im.width, h = im.height;
  if (fine.width != w * factor || fine.height != h * factor) return 0;
  const auto cov = covered_mask(im);
  const auto interior = interior_mask(cov, w, h);
  const auto fine_cov = covered_mask(fine);
  std::size_t count = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::size_t p = static_cast<std::size_t>(y) * w + x;
      if (!interior[p] || cov[p]) continue;
      int under = 0;
      for (int dy = 0; dy < factor; ++dy)
        for (int dx = 0; dx < factor; ++dx)
          under += fine_cov[static_cast<std::size_t>(y * factor + dy) * fine.width + x * factor + dx];
      count += 2 * under >= factor * factor;
    }
  return count;
}

}  // namespace surf4::metrics
