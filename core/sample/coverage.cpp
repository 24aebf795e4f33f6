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

// Max (dilate) or min (erode) over a (2r+1)² square, outside the image counting as unset for
// dilation and as set for erosion (so closing does not eat the image border).
std::vector<uint8_t> square_filter(const std::vector<uint8_t>& m, int w, int h, int r, bool dilate) {
  std::vector<uint8_t> tmp(m.size()), out(m.size());
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      bool v = !dilate;
      for (int dx = -r; dx <= r; ++dx) {
        const int xx = x + dx;
        const bool s = (xx < 0 || xx >= w) ? !dilate : m[static_cast<std::size_t>(y) * w + xx] != 0;
        v = dilate ? (v || s) : (v && s);
      }
      tmp[static_cast<std::size_t>(y) * w + x] = v;
    }
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      bool v = !dilate;
      for (int dy = -r; dy <= r; ++dy) {
        const int yy = y + dy;
        const bool s = (yy < 0 || yy >= h) ? !dilate : tmp[static_cast<std::size_t>(yy) * w + x] != 0;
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
  return square_filter(square_filter(mask, width, height, r, true), width, height, r, false);
}

double hole_fraction(const std::vector<uint8_t>& footprint, const std::vector<uint8_t>& covered) {
  if (footprint.size() != covered.size()) throw std::invalid_argument("hole_fraction: size mismatch");
  std::size_t in = 0, holes = 0;
  for (std::size_t i = 0; i < footprint.size(); ++i)
    if (footprint[i]) ++in, holes += covered[i] == 0;
  return in ? double(holes) / double(in) : 0.0;
}

}  // namespace surf4
