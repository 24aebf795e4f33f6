// One suite of scenes rendered by both backends (fidget's backend-independent pattern): the
// same pixels lit, mean absolute difference <= 0.5/255, <= 0.5 % of pixels off by > 2/255; and
// the same check failing on a scene with one angle off by 0.5 degrees or ki off by 10 %.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>

#include "gl/image_diff.h"
#include "tests/gl/backend_scenes.h"

namespace surf4::test {
namespace {

std::string describe(const ImageComparison& c) {
  char b[256];
  std::snprintf(b, sizeof b, "mean %.4f/255, max %.2f/255, >1/255 %.3f %%, >2/255 %.3f %%, coverage mismatch %zu (lit %zu / %zu)",
                255 * c.mean_error, 255 * c.max_error, 100 * c.share_over_1, 100 * c.share_over_2, c.coverage_mismatch,
                c.lit_a, c.lit_b);
  return b;
}

class BackendDiff : public ::testing::TestWithParam<BackendScene> {};

TEST_P(BackendDiff, GlMatchesSplatter) {
  const BackendScene& scene = GetParam();
  const PreparedScene p = prepare(scene);
  const Image raster = render_raster(p);
  const Image gl = render_gl(p);
  const ImageComparison c = compare_images(raster, gl);
  std::size_t bytes = 0;  // 8-bit (or float) channel values that differ at all
  for (std::size_t i = 0; i < raster.rgba8.size(); ++i) bytes += raster.rgba8[i] != gl.rgba8[i];
  for (std::size_t i = 0; i < raster.rgbaf.size(); ++i) bytes += raster.rgbaf[i] != gl.rgbaf[i];
  std::printf("[ scene    ] %-24s %7zu points: %s, %zu channel values differ\n", scene.name.c_str(), p.points.count,
              describe(c).c_str(), bytes);
  EXPECT_GT(c.lit_a, static_cast<std::size_t>(0.02 * c.width * c.height)) << "the scene shows almost nothing";
  EXPECT_EQ(c.coverage_mismatch, 0u) << describe(c);
  EXPECT_LE(c.mean_error, 0.5 / 255) << describe(c);
  EXPECT_LE(c.share_over_2, 0.005) << describe(c);
}

// Stricter than the tolerance, and what gl/README.md claims for llvmpipe: with float output the
// two backends agree bit for bit (one shading source, IEEE blending in buffer order, the add
// tone map on the CPU for both). A driver whose arithmetic differs fails here first.
TEST_P(BackendDiff, FloatOutputIsBitIdenticalOnLlvmpipe) {
  BackendScene scene = GetParam();
  scene.format = Image::Format::RGBAF32;
  const PreparedScene p = prepare(scene);
  const Image raster = render_raster(p), gl = render_gl(p);
  std::size_t differing = 0;
  for (std::size_t i = 0; i < raster.rgbaf.size(); ++i) differing += std::memcmp(&raster.rgbaf[i], &gl.rgbaf[i], sizeof(float)) != 0;
  EXPECT_EQ(differing, 0u) << "float values that differ, of " << raster.rgbaf.size();
}

INSTANTIATE_TEST_SUITE_P(Scenes, BackendDiff, ::testing::ValuesIn(backend_suite()),
                         [](const ::testing::TestParamInfo<BackendScene>& info) { return info.param.name; });

// The check must see real errors: GL rendered with one change, the splatter without.
ImageComparison perturbed(const BackendScene& scene, const BackendScene& changed) {
  const Image raster = render_raster(prepare(scene));
  const Image gl = render_gl(prepare(changed));
  return compare_images(raster, gl);
}

TEST(BackendDiffSensitivity, HalfDegreeOffOneAngleFails) {
  BackendScene scene{.name = "a_over_size1"};
  for (int axis : {0, 3}) {
    BackendScene changed = scene;
    changed.angles[axis] += 0.5;
    const ImageComparison c = perturbed(scene, changed);
    std::printf("[ perturbed] angle %d + 0.5 deg: %s\n", axis + 1, describe(c).c_str());
    EXPECT_FALSE(within(c)) << describe(c);
  }
}

TEST(BackendDiffSensitivity, SilhouetteTenPercentOffFails) {
  for (const char* preset : {"k", "a"}) {
    BackendScene scene{.name = "silhouette", .preset = preset};
    BackendScene changed = scene;
    changed.light.silhouette *= 1.1;
    const ImageComparison c = perturbed(scene, changed);
    std::printf("[ perturbed] preset %s, ki x 1.1: %s\n", preset, describe(c).c_str());
    EXPECT_FALSE(within(c)) << describe(c);
  }
}

}  // namespace
}  // namespace surf4::test
