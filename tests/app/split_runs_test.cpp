// Work split into pieces that a scheduler runs anywhere (here GNU parallel, as scripts/pieces
// and the README show): `animate --frame-range` pieces are the whole sequence's frames, pixel
// for pixel, and `profile --cells` pieces merged (`profile --merge`) are the whole table,
// timing columns aside. Bad ranges and bad merges are usage errors.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "core/io/image_io.h"
#include "core/os/process.h"
#include "tests/support/cli_run.h"

namespace {

namespace fs = std::filesystem;

std::string folder(const std::string& name) { return surf4::test::fresh_folder("split_runs", name); }

// `scripts/pieces N K | parallel COMMAND` (each {} an A:B range, {#} the piece number from 1).
int run_pieces(int n, int k, const std::string& command) {
  const std::string line = std::string(SURF4_SOURCE_DIR) + "/scripts/pieces " + std::to_string(n) + " " + std::to_string(k) +
                           " | parallel -j2 --halt now,fail=1 '" + command + "' 2>/dev/null";
  return std::system(line.c_str());
}

// A PNG's bytes without its Description text chunk (the command line, which names each
// piece's own command): every other chunk, pixels and scene included, in file order.
std::string png_without_command_line(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  const std::string d((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::string out = d.substr(0, 8);
  for (std::size_t i = 8; i + 12 <= d.size();) {
    const auto b = [&](std::size_t j) { return static_cast<uint32_t>(static_cast<unsigned char>(d[j])); };
    const std::size_t n = (b(i) << 24) | (b(i + 1) << 16) | (b(i + 2) << 8) | b(i + 3);
    if (!(d.compare(i + 4, 4, "tEXt") == 0 && d.compare(i + 8, 12, std::string("Description\0", 12)) == 0))
      out += d.substr(i, 12 + n);
    i += 12 + n;
  }
  return out;
}

const std::string kScene = "--preset d --depth 14 --refine 1 --size 64x64 --to 0,90,0,0,90,0 --frames 7";

TEST(SplitRuns, AnimateFrameRangesAreTheWholeSequence) {
  if (surf4::find_program("parallel").empty()) GTEST_SKIP() << "GNU parallel not installed (Debian package parallel)";
  const std::string whole = folder("anim_whole"), pieces = folder("anim_pieces");
  const surf4::test::CliResult r = surf4::test::run_cli("animate " + kScene + " -o " + whole + "/f_%04d.png");
  ASSERT_EQ(r.status, 0) << r.err;
  ASSERT_EQ(run_pieces(7, 3, std::string(SURF4_BINARY) + " animate " + kScene + " --frame-range {} -o " + pieces + "/f_%04d.png"), 0);
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(pieces)) files += e.is_regular_file();
  EXPECT_EQ(files, 7u) << "three pieces make frames 0..6 and nothing else";
  for (int k = 0; k < 7; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "/f_%04d.png", k);
    surf4::ImageMetadata mw, mp;
    const surf4::Image a = surf4::read_image(whole + name, &mw), b = surf4::read_image(pieces + name, &mp);
    EXPECT_EQ(a.width, b.width);
    EXPECT_EQ(a.rgba8, b.rgba8) << "frame " << k;
    EXPECT_EQ(png_without_command_line(whole + name), png_without_command_line(pieces + name))
        << "frame " << k << ": byte for byte but the command line";
    EXPECT_EQ(mw.parameters, mp.parameters) << "frame " << k << ": the same scene, scale and centre";
    // Each piece's metadata names its own command.
    EXPECT_NE(mp.command_line.find("--frame-range"), std::string::npos) << mp.command_line;
    EXPECT_EQ(mw.command_line.find("--frame-range"), std::string::npos) << mw.command_line;
  }
}

std::vector<std::vector<std::string>> read_rows(const std::string& path) {
  std::vector<std::vector<std::string>> rows;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> v;
    std::stringstream ss(line);
    std::string item;
    while (std::getline(ss, item, ',')) v.push_back(item);
    if (!line.empty() && line.back() == ',') v.emplace_back();
    rows.push_back(v);
  }
  return rows;
}

const std::string kGrid = "--preset d --depths 8:12:4 --refines 0:1 --size 64x64 --splat point";

TEST(SplitRuns, ProfileCellsMergedAreTheWholeTable) {
  if (surf4::find_program("parallel").empty()) GTEST_SKIP() << "GNU parallel not installed (Debian package parallel)";
  const std::string dir = folder("profile");
  surf4::test::CliResult r = surf4::test::run_cli("profile " + kGrid + " -o " + dir + "/whole.csv");
  ASSERT_EQ(r.status, 0) << r.err;
  ASSERT_EQ(run_pieces(4, 3, std::string(SURF4_BINARY) + " profile " + kGrid + " --cells {} -o " + dir + "/p{#}.csv"), 0);
  const bool plot = !surf4::find_program("gnuplot").empty();
  r = surf4::test::run_cli("profile --merge " + dir + "/p3.csv " + dir + "/p1.csv " + dir + "/p2.csv -o " + dir + "/all.csv" +
                           (plot ? " --plot " + dir + "/all.png" : ""));
  ASSERT_EQ(r.status, 0) << r.err;
  const auto whole = read_rows(dir + "/whole.csv"), all = read_rows(dir + "/all.csv");
  ASSERT_EQ(whole.size(), 5u);  // the header and 4 cells
  ASSERT_EQ(all.size(), whole.size());
  EXPECT_EQ(all[0], whole[0]);
  for (std::size_t i = 1; i < whole.size(); ++i) {
    ASSERT_EQ(all[i].size(), whole[i].size());
    for (std::size_t c = 0; c < whole[0].size(); ++c) {
      const std::string& col = whole[0][c];
      if (col.rfind("ms_", 0) == 0 || col == "peak_rss_delta_bytes") continue;  // measured where each piece ran
      EXPECT_EQ(all[i][c], whole[i][c]) << "row " << i << ", " << col;
    }
  }
  if (plot) {
    ASSERT_TRUE(fs::exists(dir + "/all.png"));
    EXPECT_GT(fs::file_size(dir + "/all.png"), 10000u);
  }
}

TEST(SplitRuns, BadRangesAndMergesAreUsageErrors) {
  const std::string dir = folder("bad");
  struct Case {
    std::string args, message;
  };
  const Case cases[] = {
      {"animate " + kScene + " --frame-range 5:3 -o " + dir + "/f_%04d.png", "the range is empty"},
      {"animate " + kScene + " --frame-range 0:1000 -o " + dir + "/f_%04d.png", "beyond the animation's 7 frames"},
      {"animate " + kScene + " --frame-range 2 -o " + dir + "/f_%04d.png", "expected A:B"},
      {"animate " + kScene + " --frame-range -1:3 -o " + dir + "/f_%04d.png", "expected A:B"},
      {"animate " + kScene + " --frame-range 0:3 -o " + dir + "/a.gif", "splits image sequences"},
      {"profile " + kGrid + " --cells 3:1 -o " + dir + "/x.csv", "the range is empty"},
      {"profile " + kGrid + " --cells 0:99 -o " + dir + "/x.csv", "beyond the grid's 4 cells"},
  };
  for (const Case& c : cases) {
    const surf4::test::CliResult r = surf4::test::run_cli(c.args);
    EXPECT_EQ(r.status, 2) << c.args << ": " << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.args << ": " << r.err;
  }
  EXPECT_TRUE(fs::is_empty(dir)) << "nothing is written";

  // Two pieces, then merges that overlap, miss a cell, or mix in another table.
  ASSERT_EQ(surf4::test::run_cli("profile " + kGrid + " --cells 0:2 -o " + dir + "/a.csv").status, 0);
  ASSERT_EQ(surf4::test::run_cli("profile " + kGrid + " --cells 1:4 -o " + dir + "/b.csv").status, 0);
  ASSERT_EQ(surf4::test::run_cli("profile " + kGrid + " --cells 2:4 -o " + dir + "/c.csv").status, 0);
  std::ofstream(dir + "/other.csv") << "x,y\n1,2\n";
  const Case merges[] = {
      {"profile --merge " + dir + "/a.csv " + dir + "/b.csv -o " + dir + "/m.csv", "comes twice"},
      {"profile --merge " + dir + "/a.csv -o " + dir + "/m.csv", "2 of the grid's 4 cells are missing (2, 3)"},
      {"profile --merge " + dir + "/a.csv " + dir + "/other.csv -o " + dir + "/m.csv", "other columns"},
      {"profile --merge " + dir + "/other.csv -o " + dir + "/m.csv", "not a table of surf4 profile"},
      {"profile --merge " + dir + "/nonexistent.csv -o " + dir + "/m.csv", "nonexistent.csv"},
      {"profile --merge " + dir + "/a.csv " + dir + "/c.csv --preset a -o " + dir + "/m.csv", "--preset belongs to the runs"},
  };
  for (const Case& c : merges) {
    const surf4::test::CliResult r = surf4::test::run_cli(c.args);
    EXPECT_EQ(r.status, 2) << c.args << ": " << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.args << ": " << r.err;
    EXPECT_FALSE(fs::exists(dir + "/m.csv")) << c.args;
  }
  const surf4::test::CliResult ok = surf4::test::run_cli("profile --merge " + dir + "/a.csv " + dir + "/c.csv -o " + dir + "/m.csv");
  EXPECT_EQ(ok.status, 0) << ok.err;
}

}  // namespace
