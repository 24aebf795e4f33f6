// `surf4 profile` end to end (one row per cell with its columns, coverage improving with depth
// on a smooth preset, the gnuplot chart, bad input). Its parts (the nearest-point grid, mask
// closing, the hole fraction) are tested in tests/core/sample.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "tests/support/cli_run.h"
#include "core/io/animation_io.h"
#include "core/os/process.h"

namespace {

namespace fs = std::filesystem;

using Result = surf4::test::CliResult;

Result run(const std::string& args, const std::string& env = "") { return surf4::test::run_cli(args, env); }

std::string folder(const std::string& name) { return surf4::test::fresh_folder("profile_test", name); }

using Row = std::map<std::string, std::string>;

std::vector<Row> read_csv(const std::string& path, std::vector<std::string>* header) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  auto split = [](const std::string& s) {
    std::vector<std::string> out;
    std::stringstream ss(s);
    std::string item;
    while (std::getline(ss, item, ',')) out.push_back(item);
    if (!s.empty() && s.back() == ',') out.push_back("");
    return out;
  };
  *header = split(line);
  std::vector<Row> rows;
  while (std::getline(in, line)) {
    const std::vector<std::string> v = split(line);
    EXPECT_EQ(v.size(), header->size()) << line;
    Row r;
    for (std::size_t i = 0; i < v.size() && i < header->size(); ++i) r[(*header)[i]] = v[i];
    rows.push_back(r);
  }
  return rows;
}

TEST(ProfileCommand, OneRowPerCellAndCoverageFallsWithDepth) {
  const std::string dir = folder("table");
  // Preset d, the Clifford torus: smooth and without boundary.
  Result r = run("profile --preset d --depths 8:16:4 --refines 0:1 --size 64x64 --splat point -o " + dir + "/t.csv");
  ASSERT_EQ(r.status, 0) << r.err;
  std::vector<std::string> header;
  const std::vector<Row> rows = read_csv(dir + "/t.csv", &header);
  const std::vector<std::string> expected = {"depth", "refine", "leaves", "seeds", "points", "ms_explore", "ms_seed", "ms_refine_1",
                                             "ms_sample", "point_bytes", "peak_rss_delta_bytes", "coverage_max", "coverage_p99",
                                             "coverage_mean", "hole_fraction", "cell", "cells"};
  EXPECT_EQ(header, expected);
  ASSERT_EQ(rows.size(), 6u);
  const int depths[] = {8, 8, 12, 12, 16, 16};
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(std::stoi(rows[i].at("depth")), depths[i]);
    EXPECT_EQ(std::stoi(rows[i].at("refine")), static_cast<int>(i % 2));
    EXPECT_EQ(rows[i].at("ms_refine_1").empty(), i % 2 == 0) << "a refinement time only where there is a step";
    EXPECT_EQ(std::stoull(rows[i].at("point_bytes")), 48 * std::stoull(rows[i].at("points")));
    const double h = std::stod(rows[i].at("hole_fraction"));
    EXPECT_GE(h, 0.0);
    EXPECT_LE(h, 1.0);
    EXPECT_LE(std::stod(rows[i].at("coverage_p99")), std::stod(rows[i].at("coverage_max")));
    EXPECT_LE(std::stod(rows[i].at("coverage_mean")), std::stod(rows[i].at("coverage_p99")));
  }
  for (int refine = 0; refine < 2; ++refine)
    for (int k = 0; k + 1 < 3; ++k) {
      const Row& coarse = rows[2 * k + refine];
      const Row& fine = rows[2 * (k + 1) + refine];
      EXPECT_LT(std::stod(fine.at("coverage_p99")), std::stod(coarse.at("coverage_p99")))
          << "refine " << refine << ", depth " << fine.at("depth");
      EXPECT_LT(std::stod(fine.at("coverage_max")), std::stod(coarse.at("coverage_max")));
      EXPECT_LT(std::stod(fine.at("hole_fraction")), std::stod(coarse.at("hole_fraction")));
    }
  // Surfels (the default) cover at least what point splats cover, cell by cell: the holes that
  // needed more points close with the footprints.
  r = run("profile --preset d --depths 8:16:4 --refines 0:1 --size 64x64 -o " + dir + "/s.csv");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::vector<Row> surfel_rows = read_csv(dir + "/s.csv", &header);
  ASSERT_EQ(surfel_rows.size(), rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i)
    EXPECT_LE(std::stod(surfel_rows[i].at("hole_fraction")), std::stod(rows[i].at("hole_fraction")) + 1e-12) << "row " << i;
  EXPECT_LT(std::stod(surfel_rows.back().at("hole_fraction")), 0.01);
  EXPECT_EQ(run("profile --preset d --depths 8 --refines 0 --splat disc -o " + dir + "/x.csv").status, 2);
}

TEST(ProfileCommand, PlotNeedsGnuplotAndMakesAPng) {
  const std::string dir = folder("plot");
  const std::string args = "profile --preset d --depths 8:12:4 --refines 0:1 --size 64x64 -o " + dir + "/t.csv --plot " + dir + "/t.png";
  Result absent = run(args, "env PATH=/nonexistent");
  EXPECT_EQ(absent.status, 2);
  EXPECT_NE(absent.err.find("gnuplot-nox"), std::string::npos) << absent.err;
  EXPECT_FALSE(fs::exists(dir + "/t.csv")) << "refused before any work";
  if (surf4::find_program("gnuplot").empty()) GTEST_SKIP() << "gnuplot not installed (Debian package gnuplot-nox): chart not drawn";
  Result r = run(args);
  ASSERT_EQ(r.status, 0) << r.err;
  ASSERT_TRUE(fs::exists(dir + "/t.png"));
  std::ifstream png(dir + "/t.png", std::ios::binary);
  char magic[8] = {0};
  png.read(magic, 8);
  EXPECT_EQ(std::string(magic + 1, 3), "PNG");
  EXPECT_GT(fs::file_size(dir + "/t.png"), 10000u);
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(dir)) files.push_back(e.path().filename().string());
  std::sort(files.begin(), files.end());
  EXPECT_EQ(files, (std::vector<std::string>{"t.csv", "t.png"})) << "no temporary or scratch file is left";
}

TEST(ProfileCommand, BadInputExitsTwo) {
  const std::string dir = folder("bad");
  struct Case {
    std::string args, message;
  };
  const std::vector<Case> cases = {
      {"--depths 20:12", "backwards"},   {"--depths 1x:4", "FROM[:TO[:STEP]]"}, {"--refines 0:9", "0..8"},
      {"--depths 8:12:0", "step"},       {"--reference-refine 1 --refines 0:2", "denser"},
      {"--size 10", "WxH"},              {"--plot " + dir + "/p.svg", "PNG"},     {"--angles 1,2,3", "6"},
  };
  for (const Case& c : cases) {
    Result r = run("profile --preset d " + c.args + " -o " + dir + "/t.csv");
    EXPECT_EQ(r.status, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.args << "\n" << r.err;
  }
  EXPECT_EQ(run("profile --depths 8 -o " + dir + "/t.csv").status, 2);  // no map
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 0);
}

}  // namespace
