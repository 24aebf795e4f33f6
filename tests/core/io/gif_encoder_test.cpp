// surf4's GIF encoder (core/io/gif_encoder.h): LZW round trips, and frame delays.
#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "core/io/animation_io.h"
#include "core/io/gif_encoder.h"
#include "core/io/image_io.h"
#include "tests/support/cli_run.h"

namespace {

// A fresh, empty folder for one test.
std::string folder(const std::string& name) { return surf4::test::fresh_folder("gif_encoder_test", name); }

// A frame of at most 256 colours goes through LZW and back exactly, across table resets.
TEST(GifEncoder, FewColoursRoundTripExactly) {
  const std::string dir = folder("lzw");
  std::mt19937 rng(7);
  surf4::Image im = surf4::Image::make(300, 200, surf4::Image::Format::RGBA8);
  for (std::size_t i = 0; i < im.pixels(); ++i) {
    const uint32_t c = rng() % 256;  // 256 colours, noisy: thousands of codes, many clears
    im.rgba8[4 * i] = static_cast<uint8_t>(c);
    im.rgba8[4 * i + 1] = static_cast<uint8_t>(255 - c);
    im.rgba8[4 * i + 2] = static_cast<uint8_t>((c * 7) & 0xFF);
    im.rgba8[4 * i + 3] = 255;
  }
  for (int y = 0; y < 40; ++y)  // and a run-heavy stripe of colour 0
    for (int x = 0; x < 300; ++x) {
      uint8_t* p = &im.rgba8[4 * (static_cast<std::size_t>(y) * 300 + x)];
      p[0] = 0, p[1] = 255, p[2] = 0;
    }
  const surf4::GifFrame f = surf4::quantize_frame(im);
  EXPECT_EQ(f.palette.size, 256);
  std::vector<uint8_t> bytes = surf4::gif_header(300, 200, "test");
  for (int k = 0; k < 2; ++k) {
    const std::vector<uint8_t> fr = surf4::encode_gif_frame(f, surf4::gif_delay(k, 25));
    bytes.insert(bytes.end(), fr.begin(), fr.end());
  }
  bytes.push_back(surf4::kGifTrailer);
  const std::string path = dir + "/few.gif";
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  const std::vector<surf4::Image> back = surf4::read_animation_frames(path);
  ASSERT_EQ(back.size(), 2u);
  for (const surf4::Image& b : back) {
    ASSERT_EQ(b.width, 300);
    ASSERT_EQ(b.height, 200);
    for (std::size_t i = 0; i < im.pixels(); ++i)
      for (int c = 0; c < 3; ++c) ASSERT_EQ(b.rgba8[4 * i + c], im.rgba8[4 * i + c]) << "pixel " << i;
  }
}

TEST(GifEncoder, DelaysKeepTheAverageRate) {
  int sum = 0;
  for (int k = 0; k < 30; ++k) sum += surf4::gif_delay(k, 30);
  EXPECT_EQ(sum, 100);
  EXPECT_EQ(surf4::gif_delay(0, 30), 3);
  EXPECT_EQ(surf4::gif_delay(0, 10), 10);
  EXPECT_EQ(surf4::gif_delay(5, 200), 1);  // never 0 (some viewers read 0 as "as slow as you like")
}

}  // namespace
