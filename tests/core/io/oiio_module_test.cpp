// The OpenImageIO module's background load (core/io/oiio_module.h) and the PNG files surf4
// encodes itself (core/io/detail/png_encoder.h).
#include <gtest/gtest.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <thread>

#include "core/io/detail/png_encoder.h"
#include "core/io/image_io.h"
#include "core/io/oiio_module.h"
#include "core/util/timing.h"
#include "tests/support/cli_run.h"

namespace {

// In a fresh process (a death test run as "threadsafe" re-executes this program): the module
// loads on a background thread while a parallel stage runs; the stage finishes in its own
// time, not after the load (the dynamic loader's lock held by the load used to stall
// oneTBB's first arena until the load was done, and the load was charged to that stage).
void preload_beside_a_stage() {
  surf4::preload_oiio_module();
  // The stage starts once the load is under way (on a busy machine the thread starts late).
  const auto t_wait = std::chrono::steady_clock::now();
  while (!surf4::oiio_load_times().background && surf4::ms_since(t_wait) < 10000) std::this_thread::yield();
  const auto t0 = std::chrono::steady_clock::now();
  std::atomic<long> sum{0};
  tbb::task_arena arena(2);
  arena.execute([&] { tbb::parallel_for(0, 1000, [&](int i) { sum += i; }); });
  const double ms_stage = surf4::ms_since(t0);
  const bool still_loading = surf4::oiio_load_times().ms_loading == 0;
  surf4::oiio_module();
  const surf4::OiioLoadTimes lt = surf4::oiio_load_times();
  std::fprintf(stderr, "stage %.1f ms, load %.1f ms (background %d, still loading after the stage %d), sum %ld\n",
               ms_stage, lt.ms_loading, lt.background ? 1 : 0, still_loading ? 1 : 0, sum.load());
  // A linked module (sanitizer builds) loads in no time: there is nothing to overlap.
  if (lt.ms_loading < 30) std::exit(0);
  // The stage ended while the load went on, and took a fraction of it.
  std::exit(lt.background && still_loading && ms_stage < 0.5 * lt.ms_loading ? 0 : 1);
}

TEST(OiioModuleDeathTest, PreloadIsNotChargedToTheStageBesideIt) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(preload_beside_a_stage(), testing::ExitedWithCode(0), "stage");
}

// surf4's PNG files read back, through OpenImageIO, as the pixels and metadata written.
TEST(PngEncoder, RoundTripsPixelsAndMetadataThroughOpenImageIo) {
  const std::string dir = surf4::test::fresh_folder("png_encoder", "roundtrip");
  for (const auto& [w, h] : {std::pair{1, 1}, {3, 2}, {300, 200}, {17, 131}}) {
    std::mt19937 rng(static_cast<unsigned>(w * 1000 + h));
    surf4::Image im = surf4::Image::make(w, h, surf4::Image::Format::RGBA8);
    for (std::size_t i = 0; i < im.rgba8.size(); ++i)
      im.rgba8[i] = static_cast<uint8_t>(i % 7 == 0 ? rng() : (i / 4) % 251);  // runs and noise
    const surf4::ImageMetadata meta{"surf4 render --preset a -o x.png", {{"scene", "a = 1\nb = \"two\""}}};
    const std::string path = dir + "/im" + std::to_string(w) + "x" + std::to_string(h) + ".png";
    surf4::write_image(im, path, meta);
    surf4::ImageMetadata back;
    const surf4::Image read = surf4::read_image(path, &back);
    ASSERT_EQ(read.width, w);
    ASSERT_EQ(read.height, h);
    ASSERT_EQ(read.format, surf4::Image::Format::RGBA8);
    EXPECT_EQ(read.rgba8, im.rgba8) << path;
    EXPECT_EQ(back.command_line, meta.command_line);
    ASSERT_EQ(back.parameters.size(), 1u);
    EXPECT_EQ(back.parameters[0].first, "scene");
    EXPECT_EQ(back.parameters[0].second, meta.parameters[0].second);
  }
}

// A float image becomes 8 bits as OpenImageIO rounds (clamped; NaN as 0).
TEST(PngEncoder, FloatImagesRoundToEightBits) {
  const std::string dir = surf4::test::fresh_folder("png_encoder", "float");
  surf4::Image im = surf4::Image::make(4, 1, surf4::Image::Format::RGBAF32);
  const float v[16] = {0.0f, 1.0f, 0.5f, 1.0f, -1.0f, 2.0f, 0.25f, 1.0f, NAN, 0.999f, 0.001f, 0.0f, 0.2f, 0.4f, 0.6f, 0.8f};
  std::copy(v, v + 16, im.rgbaf.begin());
  const std::string path = dir + "/f.png";
  surf4::write_image(im, path);
  const surf4::Image read = surf4::read_image(path);
  const uint8_t want[16] = {0, 255, 128, 255, 0, 255, 64, 255, 0, 255, 0, 0, 51, 102, 153, 204};
  ASSERT_EQ(read.rgba8.size(), 16u);
  for (int i = 0; i < 16; ++i) EXPECT_EQ(read.rgba8[i], want[i]) << i;
}

TEST(PngEncoder, RefusesAnEmptyImage) {
  surf4::Image im;
  EXPECT_THROW(surf4::detail::encode_png(im, "x.png", {}), surf4::ImageFileError);
}

}  // namespace
