// `render --preset X` starts from the preset's look (core/scene/preset_looks.h), which every
// option given overrides, and a map without a look gets the automatic view
// (pipeline/auto_view.h), reported by --stats and stored in the scene.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

#include "core/io/image_io.h"
#include "core/scene/preset_looks.h"
#include "core/scene/scene.h"
#include "tests/support/cli_run.h"

namespace {

using surf4::test::run_cli;

std::string folder(const std::string& name) { return surf4::test::fresh_folder("look_test", name); }

// The share of pixels brighter than black.
double lit_fraction(const surf4::Image& im) {
  std::size_t lit = 0;
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x)
      if (im.channel(x, y, 0) + im.channel(x, y, 1) + im.channel(x, y, 2) > 0) ++lit;
  return static_cast<double>(lit) / static_cast<double>(im.pixels());
}

TEST(PresetLook, RenderPresetDWithoutOptionsLightsTheImage) {
  const std::string dir = folder("d");
  const auto r = run_cli("render --preset d -o " + dir + "/d.png --save-scene " + dir + "/d.toml");
  ASSERT_EQ(r.status, 0) << r.err;
  const surf4::Image im = surf4::read_image(dir + "/d.png");
  EXPECT_EQ(im.width, 1024);
  EXPECT_GE(lit_fraction(im), 0.10);
  const surf4::Scene s = surf4::read_scene(dir + "/d.toml");
  const surf4::PresetLook* look = surf4::find_preset_look("d");
  ASSERT_NE(look, nullptr);
  EXPECT_EQ(s.angles, look->angles);
  EXPECT_EQ(s.transfer, look->transfer);
  EXPECT_EQ(s.colormap, look->colormap);
}

TEST(PresetLook, OptionsAndSceneKeysOverrideTheLook) {
  const std::string dir = folder("override");
  // A hand-written scene that gives the colormap only: the look gives the rest.
  {
    std::ofstream f(dir + "/j.toml");
    f << "[surface]\npreset = \"j\"\n[sampling]\ndepth = 16\nrefine = 0\n[colour]\ncolormap = \"gray\"\n";
  }
  auto r = run_cli("render --scene " + dir + "/j.toml --transfer x --size 64x64 -o " + dir + "/j.png --save-scene " + dir +
                   "/out.toml");
  ASSERT_EQ(r.status, 0) << r.err;
  surf4::Scene s = surf4::read_scene(dir + "/out.toml");
  EXPECT_EQ(s.angles, surf4::find_preset_look("j")->angles);  // the look's
  EXPECT_EQ(s.colormap, "gray");                              // the file's
  EXPECT_EQ(s.transfer, "x");                                 // the command line's
  r = run_cli("render --preset j --depth 16 --refine 0 --angles 0,0,0,0,0,0 --size 64x64 -o " + dir + "/j0.png --save-scene " +
              dir + "/out0.toml");
  ASSERT_EQ(r.status, 0) << r.err;
  s = surf4::read_scene(dir + "/out0.toml");
  EXPECT_EQ(s.angles, (surf4::SceneAngles{}));
  EXPECT_EQ(s.colormap, surf4::find_preset_look("j")->colormap);
}

TEST(PresetLook, AMapWithoutAnglesGetsTheAutomaticView) {
  const std::string dir = folder("auto");
  // The plane x = z = 0 (spanned by y and w) is a segment at angles 0.
  const std::string common = "render --f \"x, z\" --depth 16 --refine 1 --size 128x128 --stats";
  auto r = run_cli(common + " -o " + dir + "/p.png --save-scene " + dir + "/p.toml");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("\"auto_view\": true"), std::string::npos) << r.out;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.out, m, std::regex("\"angles\": \\[([^\\]]*)\\]"))) << r.out;
  const surf4::Scene s = surf4::read_scene(dir + "/p.toml");
  EXPECT_NE(s.angles, (surf4::SceneAngles{}));
  EXPECT_GE(lit_fraction(surf4::read_image(dir + "/p.png")), 0.5);
  // The saved scene renders the same picture again, with no new choice.
  r = run_cli("render --scene " + dir + "/p.toml --stats -o " + dir + "/q.png");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("\"auto_view\": false"), std::string::npos) << r.out;
  const surf4::Image a = surf4::read_image(dir + "/p.png"), b = surf4::read_image(dir + "/q.png");
  EXPECT_EQ(a.rgba8, b.rgba8);
  // --angles given: kept as given.
  r = run_cli(common + " --angles 0,0,0,0,0,0 -o " + dir + "/z.png");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("\"auto_view\": false"), std::string::npos) << r.out;
  EXPECT_LT(lit_fraction(surf4::read_image(dir + "/z.png")), 0.2);
}

}  // namespace
