// `surf4 diff --suite`: the two-backend suite (pipeline/backend_suite.h) run end to end on
// OSMesa, one line and one report row per scene, the contact sheet's size; a deliberately
// wrong GL (--gl-angle-offset) fails with exit status 1; bad input is refused with 2.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "core/io/image_io.h"
#include "pipeline/backend_suite.h"
#include "tests/support/cli_run.h"

namespace {

namespace fs = std::filesystem;
using surf4::test::CliResult;

std::string tmp(const std::string& name) { return (fs::temp_directory_path() / ("surf4_diff_suite_" + name)).string(); }

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Lines of `text` that contain `needle`.
std::size_t count_lines(const std::string& text, const std::string& needle) {
  std::size_t n = 0;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) n += line.find(needle) != std::string::npos;
  return n;
}

// The contact sheet's size for n scenes (core/io/image_io.h's layout: 6 columns of 160-pixel
// tiles, 16-pixel captions, 4-pixel gaps).
int sheet_width() { return 6 * (160 + 4) + 4; }
int sheet_height(std::size_t scenes) { return static_cast<int>((3 * scenes + 5) / 6) * (160 + 16 + 4) + 4; }

TEST(DiffSuite, OsmesaPassesAndWritesTheReport) {
  const std::string png = tmp("sheet.png"), md = tmp("report.md");
  fs::remove(png), fs::remove(md);
  const CliResult r = surf4::test::run_cli("diff --suite --gl-context osmesa -o " + png + " --report " + md);
  ASSERT_EQ(r.status, 0) << r.out << r.err;
  const auto scenes = surf4::backend_suite();
  ASSERT_GE(scenes.size(), 10u);
  const std::string report = read_text(md);
  for (std::size_t i = 0; i < scenes.size(); ++i) {
    const std::string& name = scenes[i].name;
    EXPECT_EQ(count_lines(r.out, " " + name + " "), 1u) << name << "\n" << r.out;
    EXPECT_EQ(count_lines(report, "| " + std::to_string(i + 1) + " | " + name + " |"), 1u) << name << "\n" << report;
  }
  EXPECT_EQ(count_lines(r.out, "PASS"), scenes.size()) << r.out;
  EXPECT_EQ(count_lines(r.out, "FAIL"), 0u) << r.out;
  EXPECT_EQ(count_lines(report, "| PASS |"), scenes.size()) << report;
  EXPECT_NE(r.out.find("GL_RENDERER    llvmpipe"), std::string::npos) << r.out;
  EXPECT_NE(report.find("GL_RENDERER: llvmpipe"), std::string::npos) << report;
  EXPECT_NE(r.out.find(std::to_string(scenes.size()) + " of " + std::to_string(scenes.size()) + " scenes pass"),
            std::string::npos)
      << r.out;
  const surf4::Image sheet = surf4::read_image(png);
  EXPECT_EQ(sheet.width, sheet_width());
  EXPECT_EQ(sheet.height, sheet_height(scenes.size()));
  // The first scene's splatter and GL tiles (top left, image rows counted from the bottom)
  // show something, and the same thing: a lit pixel count well above the background's.
  std::size_t lit_cpu = 0, same = 0;
  const int top = sheet.height - 4 - 160;
  for (int y = top; y < top + 160; ++y)
    for (int x = 4; x < 4 + 160; ++x) {
      const bool lit = sheet.channel(x, y, 0) + sheet.channel(x, y, 1) + sheet.channel(x, y, 2) > 0.1f;
      lit_cpu += lit;
      bool equal = true;
      for (int c = 0; c < 3; ++c) equal = equal && std::abs(sheet.channel(x, y, c) - sheet.channel(x + 164, y, c)) < 4.0f / 255;
      same += equal;
    }
  EXPECT_GT(lit_cpu, 160u * 160u / 20) << "the first tile shows almost nothing";
  EXPECT_GT(same, 160u * 160u * 99 / 100);
  fs::remove(png), fs::remove(md);
}

TEST(DiffSuite, AWrongGlFailsWithStatusOne) {
  const std::string md = tmp("wrong.md");
  fs::remove(md);
  const CliResult r = surf4::test::run_cli("diff --suite --gl-angle-offset 0.5 --report " + md);
  EXPECT_EQ(r.status, 1) << r.out << r.err;
  const std::size_t n = surf4::backend_suite().size();
  EXPECT_GT(count_lines(r.out, "FAIL"), n / 2) << r.out;
  EXPECT_NE(r.err.find("scenes differ by more than the tolerance"), std::string::npos) << r.err;
  // The report is written all the same: it is what the user looks at.
  EXPECT_GT(count_lines(read_text(md), "| FAIL |"), n / 2);
  fs::remove(md);
}

TEST(DiffSuite, BadInputIsRefusedWithStatusTwo) {
  const std::string png = tmp("bad.png");
  fs::remove(png);
  for (const std::string& args :
       {std::string("diff --suite --preset b -o ") + png, std::string("diff --suite --angles 1,2,3,4,5,6 -o ") + png,
        std::string("diff --suite --gl-context nope -o ") + png, std::string("diff --suite -o ") + tmp("bad.txt"),
        std::string("diff --suite --gain 0 -o ") + png, std::string("diff --suite --gl-angle-offset nan -o ") + png,
        std::string("diff --preset a --report ") + tmp("r.md") + " -o " + png, std::string("diff --preset a --gl-angle-offset 1 -o ") + png,
        std::string("diff --preset a"), std::string("diff --suite -o ") + tmp("no_such_folder/x.png")}) {
    const CliResult r = surf4::test::run_cli(args);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.err;
    EXPECT_FALSE(r.err.empty()) << args;
    EXPECT_FALSE(fs::exists(png)) << args;
  }
  const CliResult r = surf4::test::run_cli("diff --suite --preset b -o " + png);
  EXPECT_NE(r.err.find("--preset"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--suite"), std::string::npos) << r.err;
}

TEST(DiffSuite, HelpTeachesTheSuite) {
  const CliResult r = surf4::test::run_cli("diff --help");
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.out.find("surf4 diff --suite"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("--report"), std::string::npos) << r.out;
}

}  // namespace
