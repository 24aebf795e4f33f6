// The comparison: OpenImageIO's compare() over the colour channels (through the module of
// core/io/oiio_module.h) with the 1/255 and 2/255 thresholds, alpha scanned here for coverage.
#include "gl/image_diff.h"

#include "core/io/oiio_module.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace surf4 {
namespace {

bool lit(const Image& im, std::size_t p) {
  return im.format == Image::Format::RGBA8 ? im.rgba8[4 * p + 3] > 0 : im.rgbaf[4 * p + 3] > 0.0f;
}

float value(const Image& im, std::size_t i) {
  return im.format == Image::Format::RGBA8 ? im.rgba8[i] / 255.0f : im.rgbaf[i];
}

void check_sizes(const Image& a, const Image& b) {
  if (a.width != b.width || a.height != b.height)
    throw std::invalid_argument("comparing images of different sizes: " + std::to_string(a.width) + "x" +
                                std::to_string(a.height) + " and " + std::to_string(b.width) + "x" + std::to_string(b.height));
}

}  // namespace

bool within(const ImageComparison& c, const DiffTolerance& t) {
  return c.mean_error <= t.mean_error && c.share_over_2 <= t.share_over_2 && c.coverage_mismatch <= t.coverage_mismatch;
}

ImageComparison compare_images(const Image& a, const Image& b) {
  check_sizes(a, b);
  ImageComparison c;
  c.width = a.width, c.height = a.height;
  const std::size_t pixels = a.pixels();
  if (pixels == 0) return c;
  const float margin = 1e-3f / 255.0f;
  const RgbComparison r = oiio_module().compare_rgb(a, b, 2.0f / 255.0f + margin, 1.0f / 255.0f + margin);
  c.mean_error = r.mean_error;
  c.max_error = r.max_error;
  c.psnr = r.rms_error > 0 ? r.psnr : std::numeric_limits<double>::infinity();
  c.share_over_1 = static_cast<double>(r.over_warn) / static_cast<double>(pixels);
  c.share_over_2 = static_cast<double>(r.over_fail) / static_cast<double>(pixels);
  for (std::size_t p = 0; p < pixels; ++p) {
    const bool la = lit(a, p), lb = lit(b, p);
    c.lit_a += la, c.lit_b += lb;
    c.coverage_mismatch += la != lb;
  }
  return c;
}

Image difference_image(const Image& a, const Image& b, float gain) {
  check_sizes(a, b);
  Image d = Image::make(a.width, a.height, a.format);
  for (std::size_t p = 0; p < a.pixels(); ++p) {
    float o[4] = {0.0f, 0.0f, 0.0f, 1.0f};
    if (lit(a, p) != lit(b, p)) {
      o[0] = 1.0f, o[2] = 1.0f;
    } else {
      for (int k = 0; k < 3; ++k) o[k] = std::min(1.0f, gain * std::abs(value(a, 4 * p + k) - value(b, 4 * p + k)));
    }
    for (int k = 0; k < 4; ++k) {
      if (d.format == Image::Format::RGBA8)
        d.rgba8[4 * p + k] = static_cast<uint8_t>(static_cast<int>(o[k] * 255.0f + 0.5f));  // NOLINT(bugprone-incorrect-roundings): o[k] is in [0, 1]; round half up as GL does; lround would change images
      else
        d.rgbaf[4 * p + k] = o[k];
    }
  }
  return d;
}

}  // namespace surf4
