// `surf4 eval` and `surf4 sample` end to end: the JSON shapes of docs/DESIGN.md §9, the point file
// written, and every kind of bad input refused with exit status 2 and no file left behind.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <regex>
#include <string>
#include <vector>

#include "tests/support/cli_run.h"
#include "core/io/point_io.h"

namespace {

namespace fs = std::filesystem;

using Result = surf4::test::CliResult;

Result run(const std::string& args) { return surf4::test::run_cli(args); }

// All numbers of a JSON text, in order ("inf"-style strings excluded).
std::vector<double> numbers(const std::string& json) {
  std::vector<double> out;
  std::regex num(R"(-?[0-9]+(\.[0-9]+)?([eE][-+]?[0-9]+)?)");
  for (auto it = std::sregex_iterator(json.begin(), json.end(), num); it != std::sregex_iterator(); ++it)
    out.push_back(std::stod(it->str()));
  return out;
}

std::string tmp(const std::string& name) { return (fs::temp_directory_path() / ("surf4_cli_test_" + name)).string(); }

TEST(EvalCommand, PointJsonHasValuesAndJacobian) {
  // Preset a at (1, 0.5, 0.3, -0.2): F = (y - 2zw, x - z^2 + w^2), J = [[0,1,-2w,-2z],[1,0,-2z,2w]].
  Result r = run("eval --f \"y - 2*z*w, x - z^2 + w^2\" --at 1,0.5,0.3,-0.2 --json");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out.rfind("{\"F\": [", 0), 0u) << r.out;
  EXPECT_NE(r.out.find("\"J\": [["), std::string::npos) << r.out;
  std::vector<double> v = numbers(r.out);
  ASSERT_EQ(v.size(), 2u + 8u) << r.out;
  EXPECT_NEAR(v[0], 0.5 - 2 * 0.3 * -0.2, 1e-15);
  EXPECT_NEAR(v[1], 1 - 0.09 + 0.04, 1e-15);
  const double J[8] = {0, 1, 0.4, -0.6, 1, 0, -0.6, -0.4};
  for (int i = 0; i < 8; ++i) EXPECT_NEAR(v[2 + i], J[i], 1e-15) << i;
}

TEST(EvalCommand, BoxJsonEnclosesThePointValues) {
  Result r = run("eval --f \"sin(x)*y, x + w^2\" --box 0,1,0,1,0,1,-1,1 --json");
  ASSERT_EQ(r.status, 0) << r.err;
  std::vector<double> v = numbers(r.out);
  ASSERT_EQ(v.size(), 2u * (2 + 8)) << r.out;  // every number an interval
  for (size_t i = 0; i < v.size(); i += 2) EXPECT_LE(v[i], v[i + 1]);
  EXPECT_LE(v[0], 0.0);                  // sin(x)*y over the box: [0, sin 1]
  EXPECT_GE(v[1], std::sin(1.0));
  EXPECT_LE(v[2], 0.0);                  // x + w^2: [0, 2]
  EXPECT_GE(v[3], 2.0);
  EXPECT_LT(v[1], std::sin(1.0) + 1e-9);  // and tight
}

TEST(EvalCommand, HumanReadableAndOtherDimensions) {
  Result r = run("eval --f \"x^2 + y^2 - 1\" --at 0.6,0.8");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("F1 = "), std::string::npos) << r.out;
}

TEST(EvalCommand, BadInputExitsTwoWithACaret) {
  Result r = run("eval --f \"2x + y, z\" --at 0,0,0,0");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("column 2"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("implicit multiplication"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("\n  2x + y, z\n   ^"), std::string::npos) << r.err;  // the caret under x
  EXPECT_EQ(run("eval --f \"x\" --at 1,2 --box 0,1,0,1").status, 2);
  EXPECT_EQ(run("eval --f \"x\"").status, 2);
  EXPECT_EQ(run("eval --f \"x\" --at 1,a").status, 2);
  EXPECT_EQ(run("eval --f \"x\" --box 1,0").status, 2);
  EXPECT_EQ(run("eval --f \"w\" --at 1,2").status, 2);  // w is not a variable in R2
  EXPECT_EQ(run("eval --at 1,2").status, 2);             // --f is required
}

TEST(SampleCommand, WritesPointsAndStats) {
  const std::string out = tmp("a.ply");
  fs::remove(out);
  Result r = run("sample --preset a --depth 16 --refine 1 -o " + out + " --stats");
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* key : {"\"leaves\"", "\"seeds\"", "\"points\"", "\"ms_explore\"", "\"ms_seed\"", "\"ms_refine\": [",
                          "\"ms_sample\"", "\"ms_boundary\"", "\"ms_render\"", "\"ms_total\"", "\"threads\""})
    EXPECT_NE(r.out.find(key), std::string::npos) << key << " missing from " << r.out;
  EXPECT_EQ(r.out.front(), '{');
  EXPECT_EQ(r.out.find('\n'), r.out.size() - 1) << "stdout must hold only the JSON object";
  surf4::PointSet ps = surf4::read_points(out);
  EXPECT_EQ(ps.dim, 4);
  EXPECT_EQ(ps.tangent_dim, 2);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.out, m, std::regex("\"points\": ([0-9]+)")));
  EXPECT_EQ(ps.size(), std::stoull(m[1]));
  // The same run as CSV holds the same points.
  const std::string csv = tmp("a.csv");
  ASSERT_EQ(run("sample --preset a --depth 16 --refine 1 -o " + csv).status, 0);
  surf4::PointSet pc = surf4::read_points(csv);
  EXPECT_EQ(pc.data, ps.data);
  fs::remove(out);
  fs::remove(csv);
}

TEST(SampleCommand, BadInputExitsTwoAndWritesNothing) {
  const std::string out = tmp("bad.ply");
  struct Case { std::string args, message; };
  const std::vector<Case> cases = {
      {"--preset nope", "unknown preset"},
      {"--preset a --domain 1,-1", "lo >= hi"},
      {"--preset a --domain -2,2,-2,2,-2,2,1,1", "lo >= hi"},
      {"--preset a --domain -2,2,-2", "--domain needs"},
      {"--preset a --depth 61", "--depth"},
      {"--preset a --projector fast", "--projector"},
      {"--f \"x, y, z, w\"", "components"},
      {"--f \"x +\"", "column"},
      {"--f \"x*0, y*0\"", "thick"},
  };
  for (const Case& c : cases) {
    fs::remove(out);
    Result r = run("sample " + c.args + " -o " + out);
    EXPECT_EQ(r.status, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.args << ": " << r.err;
    EXPECT_FALSE(fs::exists(out)) << c.args;
  }
  Result unwritable = run("sample --preset a --depth 12 -o /nonexistent-dir/x.ply");
  EXPECT_EQ(unwritable.status, 2) << unwritable.err;
  EXPECT_NE(unwritable.err.find("/nonexistent-dir/x.ply"), std::string::npos) << unwritable.err;
  Result ext = run("sample --preset a --depth 12 -o " + tmp("x.txt"));
  EXPECT_EQ(ext.status, 2);
  EXPECT_FALSE(fs::exists(tmp("x.txt")));
  // Neither a file nor --stats: nothing to do, said so.
  Result idle = run("sample --preset a --depth 12");
  EXPECT_EQ(idle.status, 2) << idle.err;
  EXPECT_NE(idle.err.find("nothing to do"), std::string::npos) << idle.err;
}

// --stats without -o samples and reports, and writes no file: the same counts as with one.
TEST(SampleCommand, StatsAloneWritesNoFile) {
  const std::string folder = tmp("stats_only");
  fs::remove_all(folder);
  fs::create_directories(folder);
  const fs::path before = fs::current_path();
  fs::current_path(folder);
  Result r = run("sample --preset a --depth 16 --refine 1 --stats");
  fs::current_path(before);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::is_empty(folder)) << "sample --stats without -o wrote a file";
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.out, m, std::regex("\"points\": ([0-9]+)"))) << r.out;
  const std::string points = m[1];
  EXPECT_NE(points, "0");
  EXPECT_NE(r.out.find("\"ms_write\": 0,"), std::string::npos) << r.out;
  const std::string out = tmp("stats_only.ply");
  Result w = run("sample --preset a --depth 16 --refine 1 --stats -o " + out);
  ASSERT_EQ(w.status, 0) << w.err;
  ASSERT_TRUE(std::regex_search(w.out, m, std::regex("\"points\": ([0-9]+)"))) << w.out;
  EXPECT_EQ(m[1], points);
  EXPECT_EQ(surf4::read_points(out).size(), std::stoull(points));
  fs::remove(out);
  fs::remove_all(folder);
}

// OpenImageIO lives in a module loaded on first use (core/io/oiio_module.h): commands without
// image files run without it, and a command that needs it says which file it could not load.
TEST(OiioModule, LoadedOnlyByCommandsThatWriteImages) {
  const std::string missing = "SURF4_OIIO_MODULE=/nonexistent/libsurf4_oiio.so";
  // PNG files are surf4's own (core/io/detail/png_encoder.h): a TIFF needs the module.
  const std::string ply = tmp("nomodule.ply"), png = tmp("nomodule.tif");
  fs::remove(ply);
  fs::remove(png);
  surf4::test::CliResult r = surf4::test::run_cli("sample --preset d --depth 12 --refine 1 -o " + ply, missing);
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::exists(ply));
  r = surf4::test::run_cli("eval --f \"y - 2*z*w, x - z^2 + w^2\" --at 1,2,3,4", missing);
  EXPECT_EQ(r.status, 0) << r.err;
  r = surf4::test::run_cli("presets", missing);
  EXPECT_EQ(r.status, 0) << r.err;
  r = surf4::test::run_cli("render --preset d --depth 12 --refine 1 --size 32x32 -o " + png, missing);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("/nonexistent/libsurf4_oiio.so"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(png));
  // With the module where the build put it, the same render works.
  r = surf4::test::run_cli("render --preset d --depth 12 --refine 1 --size 32x32 -o " + png);
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::exists(png));
  fs::remove(ply);
  fs::remove(png);
}

}  // namespace

// Both commands that take a bare --size read it with one parser: the same message, each with
// its own bounds, printed as a usage error (no "error: ", exit status 2), and nothing made.
TEST(SizeOption, OneMessageWithEachCommandsBounds) {
  Result r = run("demo --size 0x10 -o /nonexistent-surf4-folder/demo");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "surf4: --size: expected WxH with sides 1..16384, got '0x10'\n");
  r = run("profile --preset a --size 4x4 -o " + tmp("size_profile.csv"));
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "surf4: --size: expected WxH with sides 8..8192, got '4x4'\n");
  EXPECT_FALSE(fs::exists(tmp("size_profile.csv")));
}
