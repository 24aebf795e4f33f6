// Image files that say how they were made, truly: every frame of an animated sequence holds its
// own scene, a TIFF holds the scene, the stored command line pastes into a shell, and a scene
// names its point file relative to itself.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/io/image_io.h"
#include "core/scene/scene.h"
#include "tests/support/cli_run.h"

namespace {

namespace fs = std::filesystem;
using surf4::test::run_cli;

std::string folder(const std::string& name) { return surf4::test::fresh_folder("honest_files_test", name); }

// The scene stored in an image, written out as a scene file.
std::string scene_of(const std::string& image, const std::string& toml, std::string* command_line = nullptr) {
  surf4::ImageMetadata meta;
  (void)surf4::read_image(image, &meta);
  if (command_line) *command_line = meta.command_line;
  for (const auto& [name, value] : meta.parameters)
    if (name == "scene") {
      std::ofstream(toml) << value;
      return value;
    }
  ADD_FAILURE() << image << " holds no scene";
  return "";
}

const std::string kSmall = " --depth 16 --refine 1 --size 96x96 ";

TEST(HonestFiles, EachFrameOfASequenceRerendersFromItsOwnScene) {
  const std::string dir = folder("frames");
  auto r = run_cli("animate --preset a" + kSmall + "--from 0,0,0,0,0,0 --to 0,60,30,0,45,0 --frames 3 -o " + dir +
                   "/f_%02d.png");
  ASSERT_EQ(r.status, 0) << r.err;
  surf4::SceneAngles first{};
  for (int k = 0; k < 3; ++k) {
    const std::string frame = dir + "/f_0" + std::to_string(k) + ".png";
    const std::string toml = dir + "/s" + std::to_string(k) + ".toml";
    scene_of(frame, toml);
    const surf4::Scene s = surf4::read_scene(toml);
    if (k == 0) first = s.angles;
    else EXPECT_NE(s.angles, first) << k;
    r = run_cli("render --scene " + toml + " -o " + dir + "/r" + std::to_string(k) + ".png");
    ASSERT_EQ(r.status, 0) << r.err;
    const surf4::Image a = surf4::read_image(frame), b = surf4::read_image(dir + "/r" + std::to_string(k) + ".png");
    EXPECT_EQ(a.rgba8, b.rgba8) << "frame " << k;
  }
}

TEST(HonestFiles, TiffHoldsTheScene) {
  const std::string dir = folder("tiff");
  auto r = run_cli("render --preset b" + kSmall + "-o " + dir + "/b.tif");
  ASSERT_EQ(r.status, 0) << r.err;
  scene_of(dir + "/b.tif", dir + "/b.toml");
  const surf4::Scene s = surf4::read_scene(dir + "/b.toml");
  EXPECT_EQ(s.preset, "b");
  EXPECT_EQ(s.depth, 16);
  EXPECT_EQ(s.width, 96);
}

TEST(HonestFiles, TheStoredCommandLinePastesIntoAShell) {
  const std::string dir = folder("quote");
  // Parentheses, a space, a quote and a dollar: each needs quoting.
  const std::string out = dir + "/it's $HOME (1).png";
  auto r = run_cli("render --preset a" + kSmall + "--transfer 'atan2(y,x) + 0' -o \"" + dir + "/it's \\$HOME (1).png\"");
  ASSERT_EQ(r.status, 0) << r.err;
  std::string command;
  scene_of(out, dir + "/s.toml", &command);
  EXPECT_NE(command.find("'atan2(y,x) + 0'"), std::string::npos) << command;
  const surf4::Image before = surf4::read_image(out);
  fs::remove(out);
  // The command as stored, run by the shell, makes the same file again.
  {
    std::ofstream(dir + "/again.sh") << command << "\n";
  }
  EXPECT_EQ(std::system(("/bin/sh " + dir + "/again.sh 2>/dev/null").c_str()), 0) << command;
  ASSERT_TRUE(fs::exists(out)) << command;
  EXPECT_EQ(surf4::read_image(out).rgba8, before.rgba8);
}

TEST(HonestFiles, ASceneNamesItsPointFileRelativeToItself) {
  const std::string dir = folder("relative");
  fs::create_directories(dir + "/scenes");
  auto r = run_cli("sample --preset d --depth 16 --refine 1 -o " + dir + "/d.ply");
  ASSERT_EQ(r.status, 0) << r.err;
  r = run_cli("render --points " + dir + "/d.ply --size 64x64 -o " + dir + "/scenes/a.png --save-scene " + dir +
              "/scenes/a.toml");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(surf4::read_scene(dir + "/scenes/a.toml").points, "../d.ply");
  scene_of(dir + "/scenes/a.png", dir + "/scenes/meta.toml");
  EXPECT_EQ(surf4::read_scene(dir + "/scenes/meta.toml").points, "../d.ply");
  // Read back from anywhere: from the scene's own folder and from elsewhere.
  r = run_cli("render --scene a.toml -o b.png", "cd " + dir + "/scenes &&");
  ASSERT_EQ(r.status, 0) << r.err;
  r = run_cli("render --scene " + dir + "/scenes/a.toml -o " + dir + "/c.png");
  ASSERT_EQ(r.status, 0) << r.err;
  const surf4::Image a = surf4::read_image(dir + "/scenes/a.png");
  EXPECT_EQ(surf4::read_image(dir + "/scenes/b.png").rgba8, a.rgba8);
  EXPECT_EQ(surf4::read_image(dir + "/c.png").rgba8, a.rgba8);
}

// diff's images name a point file as render's do: relative to the image.
TEST(HonestFiles, DiffImagesNameThePointFileRelativeToThemselves) {
  const std::string dir = folder("diff_relative");
  fs::create_directories(dir + "/out");
  auto r = run_cli("sample --preset d --depth 16 --refine 1 -o " + dir + "/d.ply");
  ASSERT_EQ(r.status, 0) << r.err;
  r = run_cli("diff --points " + dir + "/d.ply --size 48x48 -o " + dir + "/out/diff.png --raster-output " + dir +
              "/out/raster.png");
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* image : {"diff", "raster"}) {
    scene_of(dir + "/out/" + image + ".png", dir + "/out/" + image + ".toml");
    EXPECT_EQ(surf4::read_scene(dir + "/out/" + image + ".toml").points, "../d.ply") << image;
  }
}

}  // namespace
