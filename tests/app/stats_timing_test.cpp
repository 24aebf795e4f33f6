// --stats times every stage of a command, and its stages add up to the command's wall time
// (ms_total): nothing, OpenImageIO's load included, hides inside another stage.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <regex>
#include <string>

#include "tests/support/cli_run.h"

namespace {

namespace fs = std::filesystem;

// The top-level numbers of a --stats object (lists such as ms_refine are left out).
std::map<std::string, double> numbers(const std::string& json) {
  std::map<std::string, double> out;
  const std::regex re("\"([a-z_0-9]+)\": (-?[0-9.eE+-]+)");
  for (auto it = std::sregex_iterator(json.begin(), json.end(), re); it != std::sregex_iterator(); ++it)
    out[(*it)[1]] = std::stod((*it)[2]);
  return out;
}

// The stages of `render`, in the order they run.
const char* const kRenderStages[] = {"ms_setup", "ms_sample", "ms_auto_view", "ms_transfer", "ms_boundary", "ms_view",
                                     "ms_lod", "ms_surfel", "ms_render", "ms_other", "ms_load", "ms_write"};

void expect_stages_add_up(const std::string& args, const char* const* stages, std::size_t count) {
  const surf4::test::CliResult r = surf4::test::run_cli(args + " --stats");
  ASSERT_EQ(r.status, 0) << args << ": " << r.err;
  const auto n = numbers(r.out);
  ASSERT_TRUE(n.count("ms_total")) << r.out;
  double sum = 0;
  for (std::size_t i = 0; i < count; ++i) {
    ASSERT_TRUE(n.count(stages[i])) << stages[i] << " missing from " << r.out;
    EXPECT_GE(n.at(stages[i]), 0.0) << stages[i];
    sum += n.at(stages[i]);
  }
  EXPECT_LE(sum, n.at("ms_total") * 1.0001) << args << ": " << r.out;
  EXPECT_GE(sum, 0.9 * n.at("ms_total")) << args << ": the stages leave more than 10 % of the wall time unnamed: " << r.out;
}

TEST(StatsTiming, RenderStagesAddUpToTheWallTime) {
  const std::string dir = surf4::test::fresh_folder("stats_timing", "render");
  for (const char* splat : {"point", "surfel"})
    expect_stages_add_up("render --preset a --depth 20 --size 256x256 --splat " + std::string(splat) + " -o " + dir + "/a.png",
                         kRenderStages, std::size(kRenderStages));
  // A TIFF loads OpenImageIO (its wait, if any, is ms_load); a PNG never does.
  expect_stages_add_up("render --preset a --depth 20 --size 256x256 -o " + dir + "/a.tif", kRenderStages,
                       std::size(kRenderStages));
  const surf4::test::CliResult png = surf4::test::run_cli("render --preset d --depth 16 --size 64x64 --stats -o " + dir + "/d.png");
  ASSERT_EQ(png.status, 0) << png.err;
  EXPECT_EQ(numbers(png.out).at("ms_load"), 0.0) << png.out;
}

TEST(StatsTiming, SampleStagesAddUpToTheWallTime) {
  const std::string dir = surf4::test::fresh_folder("stats_timing", "sample");
  const char* const stages[] = {"ms_setup", "ms_sample", "ms_write"};
  expect_stages_add_up("sample --preset a --depth 20 -o " + dir + "/a.ply", stages, std::size(stages));
  expect_stages_add_up("sample --preset a --depth 20", stages, std::size(stages));  // --stats alone: no file
}

}  // namespace
