// `render --colorbar --axes`: the image keeps its requested size and differs from the plain
// render only inside the rectangles --stats reports; animate draws them on every frame; a
// missing font is refused before any work.
#include <gtest/gtest.h>

#include <array>
#include <fstream>
#include <regex>
#include <string>
#include <vector>

#include "core/io/animation_io.h"
#include "core/io/image_io.h"
#include "tests/support/cli_run.h"

namespace {

using surf4::test::run_cli;

std::string folder(const std::string& name) { return surf4::test::fresh_folder("overlay_command_test", name); }

std::vector<std::array<int, 4>> boxes_of(const std::string& json) {
  std::vector<std::array<int, 4>> boxes;
  std::smatch m;
  EXPECT_TRUE(std::regex_search(json, m, std::regex("\"overlays\": \\[(.*)\\]\\}"))) << json;
  const std::string body = m[1];
  const std::regex box("\\[([0-9]+), ([0-9]+), ([0-9]+), ([0-9]+)\\]");
  for (auto it = std::sregex_iterator(body.begin(), body.end(), box); it != std::sregex_iterator(); ++it)
    boxes.push_back({std::stoi((*it)[1]), std::stoi((*it)[2]), std::stoi((*it)[3]), std::stoi((*it)[4])});
  return boxes;
}

const std::string kScene = "render --preset c --depth 16 --refine 1 --size 300x200 --stats";

TEST(OverlayCommand, ColorbarAndAxesChangeOnlyTheirRectangles) {
  const std::string dir = folder("render");
  auto plain = run_cli(kScene + " -o " + dir + "/plain.png");
  ASSERT_EQ(plain.status, 0) << plain.err;
  EXPECT_TRUE(boxes_of(plain.out).empty());
  for (const std::string aids : {"--colorbar", "--axes", "--colorbar --axes"}) {
    auto r = run_cli(kScene + " " + aids + " -o " + dir + "/aid.png");
    ASSERT_EQ(r.status, 0) << r.err;
    const auto boxes = boxes_of(r.out);
    EXPECT_EQ(boxes.size(), aids == "--colorbar --axes" ? 2u : 1u) << aids;
    const surf4::Image a = surf4::read_image(dir + "/plain.png"), b = surf4::read_image(dir + "/aid.png");
    ASSERT_EQ(b.width, 300);
    ASSERT_EQ(b.height, 200);
    std::size_t inside_changed = 0, outside_changed = 0;
    for (int y = 0; y < 200; ++y)
      for (int x = 0; x < 300; ++x) {
        bool differs = false;
        for (int c = 0; c < 4; ++c) differs = differs || a.rgba8[4 * (static_cast<std::size_t>(y) * 300 + x) + c] != b.rgba8[4 * (static_cast<std::size_t>(y) * 300 + x) + c];
        bool in = false;
        const int top = 199 - y;
        for (const auto& bx : boxes) in = in || (x >= bx[0] && x < bx[0] + bx[2] && top >= bx[1] && top < bx[1] + bx[3]);
        (in ? inside_changed : outside_changed) += differs;
      }
    EXPECT_GT(inside_changed, 50u) << aids;
    EXPECT_EQ(outside_changed, 0u) << aids;
  }
}

TEST(OverlayCommand, AnimateDrawsThemOnEveryFrame) {
  const std::string dir = folder("animate");
  auto r = run_cli("animate --preset c --depth 16 --refine 1 --size 120x120 --to 0,40,0,0,0,0 --frames 2 --axes -o " + dir +
                   "/f_%d.png");
  ASSERT_EQ(r.status, 0) << r.err;
  auto plain = run_cli("animate --preset c --depth 16 --refine 1 --size 120x120 --to 0,40,0,0,0,0 --frames 2 -o " + dir +
                       "/p_%d.png");
  ASSERT_EQ(plain.status, 0) << plain.err;
  for (int k = 0; k < 2; ++k)
    EXPECT_NE(surf4::read_image(dir + "/f_" + std::to_string(k) + ".png").rgba8,
              surf4::read_image(dir + "/p_" + std::to_string(k) + ".png").rgba8)
        << k;
}

TEST(OverlayCommand, AMissingFontIsRefusedBeforeTheWork) {
  const std::string dir = folder("font");
  auto r = run_cli(kScene + " --colorbar -o " + dir + "/a.png", "SURF4_FONT=/nonexistent/f.ttf");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("/nonexistent/f.ttf"), std::string::npos) << r.err;
  EXPECT_EQ(r.out, "");
  EXPECT_FALSE(std::ifstream(dir + "/a.png").good());
}

}  // namespace
