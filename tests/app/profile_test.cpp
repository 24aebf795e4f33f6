// `surf4 profile` end to end (one row per cell with its columns, coverage improving with depth
// on a smooth preset, the gnuplot chart, bad input) and its parts: the exact nearest-point grid
// against brute force, mask closing and the hole fraction.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "tests/support/cli_run.h"
#include "core/io/animation_io.h"
#include "core/os/process.h"
#include "core/sample/coverage.h"
#include "core/sample/nearest_grid.h"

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
  Result r = run("profile --preset d --depths 8:16:4 --refines 0:1 --size 64x64 -o " + dir + "/t.csv");
  ASSERT_EQ(r.status, 0) << r.err;
  std::vector<std::string> header;
  const std::vector<Row> rows = read_csv(dir + "/t.csv", &header);
  const std::vector<std::string> expected = {"depth", "refine", "leaves", "seeds", "points", "ms_explore", "ms_seed", "ms_refine_1",
                                             "ms_sample", "point_bytes", "peak_rss_delta_bytes", "coverage_max", "coverage_p99",
                                             "coverage_mean", "hole_fraction"};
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

double brute(const std::vector<float>& pts, const float* q) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < pts.size(); i += 4) {
    double s = 0;
    for (int a = 0; a < 4; ++a) s += (double(q[a]) - pts[i + a]) * (double(q[a]) - pts[i + a]);
    best = std::min(best, s);
  }
  return std::sqrt(best);
}

TEST(NearestGrid, MatchesBruteForceNearAndFar) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0, 2 * M_PI), n(-1, 1);
  // A torus patch in R4 with a gap, and a small far cluster.
  std::vector<float> pts;
  for (int i = 0; i < 3000; ++i) {
    const double s = u(rng), t = 0.8 * u(rng);
    for (double v : {std::cos(s), std::sin(s), 0.7 * std::cos(t), 0.7 * std::sin(t)}) pts.push_back(static_cast<float>(v));
  }
  for (int i = 0; i < 20; ++i)
    for (int a = 0; a < 4; ++a) pts.push_back(static_cast<float>(5 + 0.01 * n(rng)));
  const surf4::NearestGrid grid(pts.data(), pts.size() / 4, 4);
  EXPECT_EQ(grid.size(), 3020u);
  std::vector<float> queries;
  for (int i = 0; i < 2000; ++i) {
    const double s = u(rng), t = u(rng), e = i % 10 == 0 ? 3 * n(rng) : 0.05 * n(rng);  // near S, in the gap, far off
    for (double v : {std::cos(s) + e, std::sin(s) - e, 0.7 * std::cos(t), 0.7 * std::sin(t) + e}) queries.push_back(static_cast<float>(v));
  }
  for (float v : {40.0f, -3.0f, 2.5f, 9.0f}) queries.push_back(v);  // outside the grid's key range
  const std::vector<float> d = grid.nearest_distances(queries.data(), queries.size() / 4, 4);
  ASSERT_EQ(d.size(), queries.size() / 4);
  for (std::size_t i = 0; i < d.size(); ++i) {
    const double b = brute(pts, &queries[4 * i]);
    ASSERT_EQ(d[i], static_cast<float>(b)) << "query " << i;
    const double one = grid.nearest({queries[4 * i], queries[4 * i + 1], queries[4 * i + 2], queries[4 * i + 3]});
    ASSERT_EQ(one, b) << "query " << i;
  }
  const surf4::NearestGrid empty(pts.data(), 0, 4);
  EXPECT_TRUE(std::isinf(empty.nearest({0, 0, 0, 0})));
}

TEST(Coverage, StatisticsOfTheNearestDistances) {
  // Sample: the origin. Reference: 100 points at distances 0.01, 0.02, ..., 1.00 along x.
  const std::vector<float> sample = {0, 0, 0, 0};
  std::vector<float> ref;
  for (int i = 1; i <= 100; ++i) ref.insert(ref.end(), {0.01f * i, 0, 0, 0});
  const surf4::CoverageStats s = surf4::coverage(surf4::NearestGrid(sample.data(), 1, 4), ref);
  EXPECT_EQ(s.queries, 100u);
  EXPECT_FLOAT_EQ(static_cast<float>(s.max), 1.0f);
  EXPECT_FLOAT_EQ(static_cast<float>(s.p99), 0.99f);
  EXPECT_NEAR(s.mean, 0.505, 1e-6);
}

TEST(Coverage, ClosingFillsPinholesAndHoleFractionCountsTheRest) {
  const int w = 8, h = 6;
  std::vector<uint8_t> m(w * h, 0);
  for (int y = 1; y < 5; ++y)
    for (int x = 1; x < 7; ++x) m[y * w + x] = 1;
  m[2 * w + 3] = 0;  // a pinhole
  const std::vector<uint8_t> closed = surf4::close_mask(m, w, h, 1);
  EXPECT_EQ(closed[2 * w + 3], 1) << "the pinhole is filled";
  for (int i = 0; i < w * h; ++i) {
    if (i == 2 * w + 3) continue;
    EXPECT_EQ(closed[i], m[i]) << "pixel " << i << " moved";
  }
  EXPECT_DOUBLE_EQ(surf4::hole_fraction(closed, m), 1.0 / 24);
  EXPECT_DOUBLE_EQ(surf4::hole_fraction(closed, closed), 0.0);
  EXPECT_DOUBLE_EQ(surf4::hole_fraction(std::vector<uint8_t>(4, 0), std::vector<uint8_t>(4, 0)), 0.0);
  // A footprint touching the image border keeps its border pixels.
  const std::vector<uint8_t> full(w * h, 1);
  EXPECT_EQ(surf4::close_mask(full, w, h, 2), full);
}

}  // namespace
