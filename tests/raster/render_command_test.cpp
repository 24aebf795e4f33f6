// `surf4 render` end to end: a small render with --stats, scene files that reproduce an
// image, and bad input refused with exit status 2 and no image written.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <sys/wait.h>
#include <filesystem>
#include <fstream>
#include <string>

#include "tests/support/cli_run.h"
#include "core/io/image_io.h"

namespace {

namespace fs = std::filesystem;

using CommandResult = surf4::test::CliResult;

CommandResult run(const std::string& args) { return surf4::test::run_cli(args); }

std::string temp_path(const std::string& name) { return (fs::temp_directory_path() / ("surf4_render_test_" + name)).string(); }

const std::string kSmall = "--preset d --depth 16 --refine 1 --size 96x64";

TEST(RenderCommand, RendersWithStats) {
  const std::string out = temp_path("ok.png");
  fs::remove(out);
  const CommandResult r = run("render " + kSmall + " --angles 10,20,30,40,50,60 --stats -o " + out);
  ASSERT_EQ(r.status, 0);
  EXPECT_NE(r.out.find("\"ms_render\""), std::string::npos);
  EXPECT_NE(r.out.find("\"points\""), std::string::npos);
  EXPECT_EQ(r.out.front(), '{');
  surf4::ImageMetadata meta;
  const surf4::Image im = surf4::read_image(out, &meta);
  EXPECT_EQ(im.width, 96);
  EXPECT_EQ(im.height, 64);
  EXPECT_NE(meta.command_line.find("--angles 10,20,30,40,50,60"), std::string::npos);
  ASSERT_FALSE(meta.parameters.empty());
  EXPECT_NE(meta.parameters[0].second.find("angles = [ 10.0, 20.0, 30.0, 40.0, 50.0, 60.0 ]"), std::string::npos)
      << meta.parameters[0].second;
  // Something was drawn over the black background.
  int lit = 0;
  for (std::size_t i = 0; i < im.rgba8.size(); i += 4) lit += im.rgba8[i] + im.rgba8[i + 1] + im.rgba8[i + 2] > 0;
  EXPECT_GT(lit, 500);
  fs::remove(out);
}

TEST(RenderCommand, SceneFileReproducesTheImageAndOptionsOverrideIt) {
  const std::string scene = temp_path("s.toml"), a = temp_path("a.png"), b = temp_path("b.png"), c = temp_path("c.png");
  ASSERT_EQ(run("render " + kSmall + " --angles 5,0,25,0,0,0 --colormap magma --transfer z --save-scene " + scene +
                " -o " + a).status, 0);
  ASSERT_EQ(run("render --scene " + scene + " -o " + b).status, 0);
  EXPECT_EQ(surf4::read_image(a).rgba8, surf4::read_image(b).rgba8);
  ASSERT_EQ(run("render --scene " + scene + " --colormap gray -o " + c).status, 0);
  const surf4::Image gray = surf4::read_image(c);
  EXPECT_NE(gray.rgba8, surf4::read_image(a).rgba8);
  for (std::size_t i = 0; i < gray.rgba8.size(); i += 4) {  // gray: r = g = b
    ASSERT_EQ(gray.rgba8[i], gray.rgba8[i + 1]);
    ASSERT_EQ(gray.rgba8[i], gray.rgba8[i + 2]);
  }
  for (const auto& p : {scene, a, b, c}) fs::remove(p);
}

TEST(PresetsCommand, ListsTheGallery) {
  const CommandResult r = run("presets --names");
  ASSERT_EQ(r.status, 0);
  for (const char* name : {"a\n", "k\n", "fig1\n", "cos\n"}) EXPECT_NE(r.out.find(name), std::string::npos) << name;
  const CommandResult table = run("presets");
  EXPECT_NE(table.out.find("y - 2*z*w, x - z^2 + w^2"), std::string::npos);
}

TEST(DemoCommand, WritesImagesAndAContactSheet) {
  const std::string dir = temp_path("demo");
  fs::remove_all(dir);
  ASSERT_EQ(run("demo -o " + dir + " --only d,cos --depth 16 --refine 1 --size 64x64 --tile 48").status, 0);
  for (const char* f : {"d.png", "cos.png", "index.png"}) EXPECT_TRUE(fs::exists(fs::path(dir) / f)) << f;
  const surf4::Image sheet = surf4::read_image((fs::path(dir) / "index.png").string());
  EXPECT_GT(sheet.width, 2 * 48);  // two tiles side by side
  surf4::ImageMetadata meta;
  surf4::read_image((fs::path(dir) / "d.png").string(), &meta);
  ASSERT_FALSE(meta.parameters.empty());
  EXPECT_NE(meta.parameters[0].second.find("preset = \"d\""), std::string::npos);
  fs::remove_all(dir);
}

TEST(RenderCommand, BadInputExitsTwoAndWritesNothing) {
  const std::string out = temp_path("bad.png");
  const std::string corrupt = temp_path("corrupt.ply");
  {
    std::ofstream f(corrupt);
    f << "ply\nformat binary_little_endian 1.0\nelement vertex 100\nproperty float x\nend_header\n\x01\x02";
  }
  const std::string bad_scene = temp_path("bad.toml");
  {
    std::ofstream f(bad_scene);
    f << "[view]\nangels = [1, 2, 3, 4, 5, 6]\n";
  }
  const std::string cases[] = {
      kSmall + " --colormap nosuchmap",
      kSmall + " --transfer \"q + 1\"",
      kSmall + " --transfer \"2x\"",
      "--preset d --depth 16 --refine 1 --size 0x0",
      "--preset d --depth 16 --refine 1 --size 20000x100",
      "--preset d --depth 16 --refine 1 --size big",
      kSmall + " --point-size 17",
      kSmall + " --composite screen",
      kSmall + " --boundary-distance nearest",
      kSmall + " --backend vulkan",
      kSmall + " --angles 1,2,3",
      kSmall + " --specular -1",
      "--points " + corrupt + " --size 64x64",
      "--preset nosuch",
      "--size 64x64",  // no surface
      "--scene " + bad_scene,
  };
  for (const std::string& c : cases) {
    fs::remove(out);
    EXPECT_EQ(run("render " + c + " -o " + out).status, 2) << c;
    EXPECT_FALSE(fs::exists(out)) << c;
  }
  for (const char* ext : {"bmpx", "jpg", "txt"}) {
    const std::string o = temp_path(std::string("bad.") + ext);
    EXPECT_EQ(run("render " + kSmall + " -o " + o).status, 2) << ext;
    EXPECT_FALSE(fs::exists(o)) << ext;
  }
  fs::remove(corrupt);
  fs::remove(bad_scene);
}

}  // namespace
