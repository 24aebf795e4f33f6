// The shared resolve's mean into 8 bits (core/render/resolve.h), whose vector loop takes 4 pixels
// at a time, against its definition one pixel at a time: Σ w·colour / Σ w, the background where
// Σ w is 0, then unorm8. Every byte must agree, for rows of every length modulo 4 and for sums
// that clamp, round at a half and come from the tiniest weights.
#include <gtest/gtest.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <random>
#include <vector>

#include "core/render/resolve.h"

namespace surf4 {
namespace {

uint8_t expected_byte(const float* px, int channel, const std::array<float, 4>& bg) {
  const bool covered = px[3] > 0.0f;
  if (!covered) return render::unorm8(bg[channel]);
  if (channel == 3) return render::unorm8(1.0f);
  const float inv = 1.0f / px[3];
  return render::unorm8(px[channel] * inv);
}

TEST(Resolve, MeanInto8BitsIsThePixelByPixelDefinition) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  const std::array<float, 4> bg = {0.1f, 0.5f, 0.9f, 0.25f};
  for (int width : {1, 2, 3, 4, 5, 7, 8, 13, 64, 257}) {
    const int height = 3;
    Image image = Image::make(width, height, Image::Format::RGBA8);
    std::vector<float> acc(4 * static_cast<std::size_t>(width) * height);
    for (std::size_t p = 0; p < acc.size() / 4; ++p) {
      float* px = acc.data() + 4 * p;
      const int kind = static_cast<int>(p % 5);
      const float w = kind == 0 ? 0.0f : kind == 1 ? 1e-30f * (1.0f + unit(rng)) : 8.0f * unit(rng) + 1e-6f;
      for (int c = 0; c < 3; ++c) px[c] = w * (kind == 3 ? 1.5f * unit(rng) : unit(rng));  // kind 3: some clamp
      if (kind == 4) px[0] = w * (127.5f / 255.0f);                                       // near a half
      px[3] = w;
    }
    for (int y = 0; y < height; ++y)
      render::resolve_row(acc.data() + 4 * static_cast<std::size_t>(y) * width, y, Composite::Mean, 1.0f, bg, image);
    std::size_t differ = 0;
    for (std::size_t p = 0; p < acc.size() / 4; ++p)
      for (int c = 0; c < 4; ++c) differ += image.rgba8[4 * p + c] != expected_byte(acc.data() + 4 * p, c, bg);
    EXPECT_EQ(differ, 0u) << "width " << width;
    // The whole-image resolve agrees with the rows'.
    Image whole = Image::make(width, height, Image::Format::RGBA8);
    render::resolve_accumulation(acc.data(), Composite::Mean, 1.0f, bg, whole);
    EXPECT_EQ(whole.rgba8, image.rgba8) << "width " << width;
  }
}

}  // namespace
}  // namespace surf4
