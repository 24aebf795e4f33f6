// Coverage statistics over the reference's nearest distances; separable square morphology.
#include "core/sample/coverage.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace surf4 {

CoverageStats coverage(const NearestGrid& sample, const std::vector<float>& reference) {
  CoverageStats s;
  std::vector<float> d = sample.nearest_distances(reference.data(), reference.size() / 4, 4);
  s.queries = d.size();
  if (d.empty()) return s;
  double sum = 0;
  for (float v : d) sum += v, s.max = std::max(s.max, double(v));
  s.mean = sum / double(d.size());
  // Nearest rank: the smallest value with at least 99 % of the distances at or below it.
  const std::size_t k = static_cast<std::size_t>(std::ceil(0.99 * double(d.size()))) - 1;
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(k), d.end());
  s.p99 = d[k];
  return s;
}

namespace {

// Max (dilate) or min (erode) over a (2r+1)² square, outside the image counting as unset.
std::vector<uint8_t> square_filter(const std::vector<uint8_t>& m, int w, int h, int r, bool dilate) {
  std::vector<uint8_t> tmp(m.size()), out(m.size());
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      bool v = !dilate;
      for (int dx = -r; dx <= r; ++dx) {
        const int xx = x + dx;
        const bool s = xx >= 0 && xx < w && m[static_cast<std::size_t>(y) * w + xx] != 0;
        v = dilate ? (v || s) : (v && s);
      }
      tmp[static_cast<std::size_t>(y) * w + x] = v;
    }
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      bool v = !dilate;
      for (int dy = -r; dy <= r; ++dy) {
        const int yy = y + dy;
        const bool s = yy >= 0 && yy < h && tmp[static_cast<std::size_t>(yy) * w + x] != 0;
        v = dilate ? (v || s) : (v && s);
      }
      out[static_cast<std::size_t>(y) * w + x] = v;
    }
  return out;
}

}  // namespace

std::vector<uint8_t> close_mask(const std::vector<uint8_t>& mask, int width, int height, int r) {
  if (mask.size() != static_cast<std::size_t>(width) * height) throw std::invalid_argument("close_mask: size mismatch");
  if (r <= 0) return mask;
  // On a copy padded by r unset pixels, so that the dilation can spill past the image border
  // and the erosion then keeps what touches it, without growing a frame along the border.
  const int pw = width + 2 * r, ph = height + 2 * r;
  std::vector<uint8_t> padded(static_cast<std::size_t>(pw) * ph, 0);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) padded[static_cast<std::size_t>(y + r) * pw + x + r] = mask[static_cast<std::size_t>(y) * width + x] != 0;
  const std::vector<uint8_t> c = square_filter(square_filter(padded, pw, ph, r, true), pw, ph, r, false);
  std::vector<uint8_t> out(mask.size());
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) out[static_cast<std::size_t>(y) * width + x] = c[static_cast<std::size_t>(y + r) * pw + x + r];
  return out;
}

double hole_fraction(const std::vector<uint8_t>& footprint, const std::vector<uint8_t>& covered) {
  if (footprint.size() != covered.size()) throw std::invalid_argument("hole_fraction: size mismatch");
  std::size_t in = 0, holes = 0;
  for (std::size_t i = 0; i < footprint.size(); ++i)
    if (footprint[i]) ++in, holes += covered[i] == 0;
  return in ? double(holes) / double(in) : 0.0;
}

}  // namespace surf4
