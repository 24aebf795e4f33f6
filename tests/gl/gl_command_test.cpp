// `surf4 render --backend gl` and `surf4 diff` end to end: the GL render equals the raster one,
// diff prints and writes its comparison, and bad input exits with status 2 writing nothing.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <regex>
#include <string>

#include "tests/support/cli_run.h"
#include "core/io/image_io.h"
#include "gl/image_diff.h"

namespace {

namespace fs = std::filesystem;

using Result = surf4::test::CliResult;

// The environment reaches the command: no shader cache under $HOME from these runs either.
Result run(const std::string& args) { return surf4::test::run_cli(args, "MESA_SHADER_CACHE_DISABLE=true"); }

std::string temp_path(const std::string& name) { return (fs::temp_directory_path() / ("surf4_gl_test_" + name)).string(); }

double json_number(const std::string& json, const std::string& key) {
  std::smatch m;
  if (!std::regex_search(json, m, std::regex("\"" + key + "\": (-?[0-9.eE+-]+)"))) return -1;
  return std::stod(m[1]);
}

const std::string kSmall = "--preset c --depth 16 --refine 1 --size 96x64 --angles 10,20,30,40,50,60";

TEST(GlRenderCommand, BackendGlRendersTheRasterImage) {
  const std::string gl = temp_path("gl.png"), raster = temp_path("raster.png");
  ASSERT_EQ(run("render " + kSmall + " --composite add --point-size 3 --backend gl -o " + gl).status, 0);
  ASSERT_EQ(run("render " + kSmall + " --composite add --point-size 3 -o " + raster).status, 0);
  const surf4::ImageComparison c = surf4::compare_images(surf4::read_image(raster), surf4::read_image(gl));
  EXPECT_EQ(c.width, 96);
  EXPECT_TRUE(surf4::within(c)) << 255 * c.mean_error;
  EXPECT_EQ(c.max_error, 0.0);  // add: the sums and the tone map are the same float arithmetic
  fs::remove(gl);
  fs::remove(raster);
}

TEST(DiffCommand, PrintsTheComparisonAndWritesTheDifference) {
  const std::string out = temp_path("diff.png"), gl = temp_path("diff_gl.exr");
  fs::remove(out);
  fs::remove(gl);
  const Result r = run("diff " + kSmall + " --json -o " + out + " --gl-output " + gl);
  ASSERT_EQ(r.status, 0);
  EXPECT_EQ(r.out.front(), '{');
  EXPECT_NE(r.out.find("\"within_tolerance\": true"), std::string::npos) << r.out;
  EXPECT_EQ(json_number(r.out, "coverage_mismatch"), 0.0) << r.out;
  EXPECT_LE(json_number(r.out, "mean_error"), 0.5 / 255) << r.out;
  EXPECT_GT(json_number(r.out, "lit_raster"), 500) << r.out;
  const surf4::Image d = surf4::read_image(out);
  EXPECT_EQ(d.width, 96);
  EXPECT_EQ(surf4::read_image(gl).format, surf4::Image::Format::RGBAF32);
  // The human-readable form names every figure of the comparison.
  const Result h = run("diff " + kSmall + " -o " + out);
  ASSERT_EQ(h.status, 0);
  for (const char* key : {"mean error", "max error", "PSNR", "> 1/255", "> 2/255", "coverage"})
    EXPECT_NE(h.out.find(key), std::string::npos) << key << " missing from\n" << h.out;
  fs::remove(out);
  fs::remove(gl);
}

TEST(DiffCommand, BadInputExitsTwoAndWritesNothing) {
  const std::string out = temp_path("bad_diff.png");
  for (const std::string& c : {kSmall + " --backend gl", kSmall + " --gain 0", kSmall + " --gain -3",
                               kSmall + " --colormap nosuch", kSmall + " --gl-output x.bmpx", std::string("--size 64x64")}) {
    fs::remove(out);
    EXPECT_EQ(run("diff " + c + " -o " + out).status, 2) << c;
    EXPECT_FALSE(fs::exists(out)) << c;
  }
  EXPECT_EQ(run("diff " + kSmall + " -o " + temp_path("bad.txt")).status, 2);
  EXPECT_EQ(run("render " + kSmall + " --backend vulkan -o " + out).status, 2);
  EXPECT_EQ(run("render " + kSmall + " --backend gl --gl-context glx -o " + out).status, 2);
  EXPECT_FALSE(fs::exists(out));
}

TEST(GlRenderCommand, EglContextRendersOnAGpuOrIsRefusedWithExitTwo) {
  const std::string out = temp_path("egl.png");
  fs::remove(out);
  const int status = run("render " + kSmall + " --backend gl --gl-context egl -o " + out).status;
  if (status == 2) {
    EXPECT_FALSE(fs::exists(out));
    GTEST_SKIP() << "no GPU: --gl-context egl refused with exit status 2";
  }
  EXPECT_EQ(status, 0);
  EXPECT_TRUE(fs::exists(out));
  fs::remove(out);
}

}  // namespace
