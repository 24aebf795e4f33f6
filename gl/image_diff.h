// Comparing two renders of one scene (the splatter's and GL's): error statistics through
// OpenImageIO's ImageBufAlgo::compare, coverage through alpha, and an amplified difference image.
#pragma once

#include <cstddef>

#include "core/io/image_io.h"

namespace surf4 {

struct ImageComparison {
  int width = 0, height = 0;
  // Over the colour channels (r, g, b) of every pixel, on the [0, 1] scale.
  double mean_error = 0;  // mean absolute difference
  double max_error = 0;
  double psnr = 0;        // dB against a peak of 1; +inf for identical images
  // Shares of pixels (0..1) with some colour channel differing by more than 1/255 and 2/255.
  // "More than" is strict: one 8-bit step is 1/255 exactly and does not count, so the
  // thresholds carry a margin of 1e-3/255 for the float rounding of k/255.
  double share_over_1 = 0, share_over_2 = 0;
  // Pixels lit in one image only (alpha > 0 in exactly one): meaningful when both were
  // rendered on a background of alpha 0, where alpha > 0 means "some point landed here".
  std::size_t coverage_mismatch = 0;
  std::size_t lit_a = 0, lit_b = 0;  // pixels with alpha > 0 in each
};

// The thresholds the GL tests hold the two backends to.
struct DiffTolerance {
  double mean_error = 0.5 / 255.0;
  double share_over_2 = 0.005;
  std::size_t coverage_mismatch = 0;
};
bool within(const ImageComparison& c, const DiffTolerance& tolerance = {});

// Both images must have the same size (else std::invalid_argument); formats may differ.
ImageComparison compare_images(const Image& a, const Image& b);

// |a − b| per colour channel times `gain`, clamped to 1, alpha 1; pixels lit in one image only
// are magenta (1, 0, 1), so coverage errors stand out from colour errors. Same format as `a`.
Image difference_image(const Image& a, const Image& b, float gain);

}  // namespace surf4
