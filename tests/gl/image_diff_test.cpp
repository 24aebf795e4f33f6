// The comparison itself: shares over 1/255 and 2/255 counted per pixel with strict thresholds
// (one 8-bit step is not "more than 1/255"), mean and max error, PSNR, coverage through alpha,
// and the difference image.
#include <gtest/gtest.h>

#include <cmath>

#include "gl/image_diff.h"

namespace surf4 {
namespace {

Image flat(int w, int h, Image::Format f, uint8_t v, uint8_t alpha = 255) {
  Image im = Image::make(w, h, f);
  for (std::size_t i = 0; i < 4 * im.pixels(); ++i) {
    const uint8_t x = (i % 4 == 3) ? alpha : v;
    if (f == Image::Format::RGBA8)
      im.rgba8[i] = x;
    else
      im.rgbaf[i] = x / 255.0f;
  }
  return im;
}

void set(Image& im, int p, int c, uint8_t v) {
  if (im.format == Image::Format::RGBA8)
    im.rgba8[4 * p + c] = v;
  else
    im.rgbaf[4 * p + c] = v / 255.0f;
}

TEST(ImageDiff, IdenticalImages) {
  const Image a = flat(10, 10, Image::Format::RGBA8, 100);
  const ImageComparison c = compare_images(a, a);
  EXPECT_EQ(c.mean_error, 0.0);
  EXPECT_EQ(c.max_error, 0.0);
  EXPECT_TRUE(std::isinf(c.psnr));
  EXPECT_EQ(c.share_over_1, 0.0);
  EXPECT_EQ(c.lit_a, 100u);
  EXPECT_TRUE(within(c));
}

TEST(ImageDiff, StepsOfOneTwoAndThreeLevels) {
  for (Image::Format f : {Image::Format::RGBA8, Image::Format::RGBAF32}) {
    const Image a = flat(10, 10, f, 100);
    Image b = a;
    set(b, 0, 0, 101);  // one step: not more than 1/255
    set(b, 1, 1, 102);  // two steps: more than 1/255, not more than 2/255
    set(b, 2, 0, 103);  // three steps, in two channels of one pixel: counted once
    set(b, 2, 2, 97);
    const ImageComparison c = compare_images(a, b);
    EXPECT_DOUBLE_EQ(c.share_over_1, 0.02);
    EXPECT_DOUBLE_EQ(c.share_over_2, 0.01);
    EXPECT_NEAR(c.max_error, 3.0 / 255, 1e-6);
    EXPECT_NEAR(c.mean_error, (1 + 2 + 3 + 3) / 255.0 / 300, 1e-8);  // over r, g, b of 100 pixels
    EXPECT_NEAR(c.psnr, 20 * std::log10(1.0 / std::sqrt((1 + 4 + 9 + 9) / (255.0 * 255.0) / 300)), 1e-3);
    EXPECT_EQ(c.coverage_mismatch, 0u);
  }
}

TEST(ImageDiff, AlphaIsCoverageNotColour) {
  const Image a = flat(4, 4, Image::Format::RGBA8, 50, 0);
  Image b = a;
  set(b, 5, 3, 255);  // lit in b only
  const ImageComparison c = compare_images(a, b);
  EXPECT_EQ(c.coverage_mismatch, 1u);
  EXPECT_EQ(c.lit_a, 0u);
  EXPECT_EQ(c.lit_b, 1u);
  EXPECT_EQ(c.max_error, 0.0);  // colour channels only
  EXPECT_FALSE(within(c));
}

TEST(ImageDiff, ToleranceBoundaries) {
  ImageComparison c;
  c.mean_error = 0.5 / 255;
  c.share_over_2 = 0.005;
  EXPECT_TRUE(within(c));
  c.mean_error = 0.51 / 255;
  EXPECT_FALSE(within(c));
  c.mean_error = 0;
  c.share_over_2 = 0.0051;
  EXPECT_FALSE(within(c));
}

TEST(ImageDiff, DifferenceImageAmplifiesAndMarksCoverage) {
  Image a = flat(4, 1, Image::Format::RGBA8, 100);
  Image b = a;
  set(b, 1, 0, 102);  // 2/255 × 32 = 64/255
  set(b, 2, 3, 0);    // lit in a only
  const Image d = difference_image(a, b, 32.0f);
  EXPECT_EQ(d.rgba8[4 * 0 + 0], 0);
  EXPECT_EQ(d.rgba8[4 * 1 + 0], 64);
  EXPECT_EQ(d.rgba8[4 * 2 + 0], 255);
  EXPECT_EQ(d.rgba8[4 * 2 + 1], 0);
  EXPECT_EQ(d.rgba8[4 * 2 + 2], 255);
  EXPECT_EQ(d.rgba8[4 * 3 + 3], 255);
}

TEST(ImageDiff, SizesMustAgree) {
  EXPECT_THROW(compare_images(flat(4, 4, Image::Format::RGBA8, 0), flat(4, 5, Image::Format::RGBA8, 0)),
               std::invalid_argument);
}

}  // namespace
}  // namespace surf4
