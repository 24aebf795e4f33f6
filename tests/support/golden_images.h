// Golden reference images: a few small scenes rendered through the library's pipeline
// (pipeline/scene_render.h, via tests/gl/backend_scenes.h) and compared with PNGs checked in
// under tests/data/golden/ (its README.md says what each shows). The two-backend diff of
// tests/gl cannot see a bug in the shading source both backends share (core/shade/shading.glsl,
// shading.h); these images can.
//
// Tolerance, on the 8-bit images, over the r, g, b and a channels of every pixel:
//   mean absolute difference  <= 0.5/255, and
//   pixels with some channel off by more than 2/255  <= 0.5 % of the image.
//
// The CPU splatter is the reference: with SURF4_UPDATE_GOLDEN=1 its instance rewrites the PNGs
// (and reports the test as skipped, so an update never passes for a check); the GL instance
// always compares, with the same images and the same tolerance. On a mismatch the rendered
// image is written next to the temporary directory's surf4_golden/ for a look.
//
// A backend folder instantiates the suite once (tests/raster/golden_image_test.cpp,
// tests/gl/golden_image_test.cpp). Include this header from one .cpp per test executable.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "core/io/image_io.h"
#include "core/render/renderer.h"
#include "tests/gl/backend_scenes.h"

namespace surf4::test {

struct GoldenCase {
  std::string name;  // tests/data/golden/<name>.png
  BackendScene scene;
};

// The scenes (tests/data/golden/README.md describes each). 128×128, an opaque dark background.
inline std::vector<GoldenCase> golden_cases() {
  const std::array<double, 4> dark{0.05, 0.05, 0.08, 1.0};
  std::vector<GoldenCase> cases;
  cases.push_back({"a_over", {.name = "a_over", .preset = "a", .size = 128, .background = dark}});
  cases.push_back({"c_add", {.name = "c_add", .preset = "c", .composite = Composite::Add, .size = 128, .background = dark}});
  cases.push_back({"b_max_boundary",
                   {.name = "b_max_boundary", .preset = "b", .composite = Composite::Max,
                    .light = {.ambient = 0.15, .specular = 2.0, .silhouette = 2.0, .boundary = 1.0},
                    .transfer = "z", .colormap = "viridis", .size = 128, .background = dark}});
  cases.push_back({"d_over_size2",
                   {.name = "d_over_size2", .preset = "d", .angles = {0, 45, 30, 60, 0, 20},
                    .point_size = 2, .transfer = "w", .colormap = "plasma", .size = 128, .background = dark}});
  return cases;
}

struct GoldenTolerance {
  double mean = 0.5 / 255;       // mean absolute difference per channel
  double pixel = 2.0 / 255;      // a pixel is "off" when some channel differs by more than this
  double off_fraction = 0.005;   // at most this fraction of pixels off
};

struct GoldenDiff {
  double mean = 0;          // over r, g, b, a of every pixel, on [0, 1]
  double off_fraction = 0;  // pixels with some channel off by more than the tolerance's `pixel`
  double max = 0;
};

inline GoldenDiff golden_diff(const Image& a, const Image& b, const GoldenTolerance& tol = {}) {
  GoldenDiff d;
  std::size_t off = 0;
  double sum = 0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) {
      double worst = 0;
      for (int c = 0; c < 4; ++c) {
        const double e = std::abs(double(a.channel(x, y, c)) - double(b.channel(x, y, c)));
        sum += e;
        worst = std::max(worst, e);
      }
      d.max = std::max(d.max, worst);
      off += worst > tol.pixel;
    }
  const double pixels = double(a.width) * a.height;
  d.mean = sum / (4 * pixels);
  d.off_fraction = double(off) / pixels;
  return d;
}

inline bool golden_within(const GoldenDiff& d, const GoldenTolerance& tol = {}) {
  return d.mean <= tol.mean && d.off_fraction <= tol.off_fraction;
}

inline std::string golden_path(const std::string& name) {
  return std::string(SURF4_SOURCE_DIR) + "/tests/data/golden/" + name + ".png";
}

inline bool golden_update_requested() {
  const char* v = std::getenv("SURF4_UPDATE_GOLDEN");
  return v != nullptr && std::string(v) == "1";
}

// The backend that renders, and whether it is the reference that SURF4_UPDATE_GOLDEN rewrites with.
struct GoldenBackend {
  std::string name;
  std::function<std::unique_ptr<Renderer>()> make;
  bool reference;
};

struct GoldenParam {
  GoldenBackend backend;
  GoldenCase golden;
};

inline std::vector<GoldenParam> golden_params(const GoldenBackend& backend) {
  std::vector<GoldenParam> out;
  for (GoldenCase& c : golden_cases()) out.push_back({backend, std::move(c)});
  return out;
}

// What gtest prints for a parameter (instead of its bytes).
inline void PrintTo(const GoldenParam& p, std::ostream* os) { *os << p.backend.name << " " << p.golden.name; }

inline std::string golden_param_name(const ::testing::TestParamInfo<GoldenParam>& info) {
  return info.param.backend.name + "_" + info.param.golden.name;
}

class GoldenImage : public ::testing::TestWithParam<GoldenParam> {};

TEST_P(GoldenImage, MatchesTheCheckedInReference) {
  const GoldenParam& p = GetParam();
  const PreparedScene scene = prepare(p.golden.scene);
  const std::unique_ptr<Renderer> renderer = p.backend.make();
  const Image im = renderer->render(scene.points, scene.uniforms, scene.settings);
  ASSERT_EQ(im.format, Image::Format::RGBA8);
  // Not a blank frame: the scene covers a good part of the image.
  std::size_t covered = 0;
  for (std::size_t i = 0; i < im.pixels(); ++i)
    for (int c = 0; c < 3; ++c)
      if (im.rgba8[4 * i + c] != std::lround(255 * scene.settings.background[c])) {
        ++covered;
        break;
      }
  EXPECT_GT(covered, im.pixels() / 10) << "the frame is almost empty";

  const std::string path = golden_path(p.golden.name);
  if (golden_update_requested() && p.backend.reference) {
    write_image(im, path);
    GTEST_SKIP() << "SURF4_UPDATE_GOLDEN=1: wrote " << path << " (look at it before committing)";
  }
  ASSERT_TRUE(std::filesystem::exists(path))
      << path << " is missing; make it with SURF4_UPDATE_GOLDEN=1 (tests/data/golden/README.md)";
  const Image golden = read_image(path);
  ASSERT_EQ(golden.width, im.width);
  ASSERT_EQ(golden.height, im.height);
  const GoldenTolerance tol;
  const GoldenDiff d = golden_diff(golden, im, tol);
  std::printf("[ golden   ] %s on %s: mean difference %.3f/255, %.3f %% of pixels off by more than %.0f/255, largest %.0f/255\n",
              p.golden.name.c_str(), p.backend.name.c_str(), 255 * d.mean, 100 * d.off_fraction, 255 * tol.pixel, 255 * d.max);
  if (!golden_within(d, tol)) {
    const std::filesystem::path dir = std::filesystem::temp_directory_path() / "surf4_golden";
    std::filesystem::create_directories(dir);
    const std::string actual = (dir / (p.backend.name + "_" + p.golden.name + ".png")).string();
    write_image(im, actual);
    ADD_FAILURE() << p.golden.name << " on " << p.backend.name << ": mean difference " << 255 * d.mean
                  << "/255 (at most " << 255 * tol.mean << "), " << 100 * d.off_fraction << " % of pixels off by more than "
                  << 255 * tol.pixel << "/255 (at most " << 100 * tol.off_fraction << " %), largest " << 255 * d.max
                  << "/255; rendered image: " << actual;
  }
}

}  // namespace surf4::test
