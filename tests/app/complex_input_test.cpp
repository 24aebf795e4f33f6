// --g on the command line: eval prints F = (Re G, Im G) and its Jacobian, sample and render take
// it like --f, and bad complex input exits 2 with a message and no output file.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "tests/support/cli_run.h"

namespace {

using surf4::test::run_cli;

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("surf4_complex_" + std::to_string(::getpid()) + "_" + name)).string();
}

TEST(ComplexCommandLine, EvalGivesTheRealMapAndItsJacobian) {
  // G = v^2 - u^5 + u at u = 1 + 0.5i, v = 0.3 - 0.2i.
  const auto r = run_cli("eval --g \"v^2 - u^5 + u\" --at 1,0.5,0.3,-0.2 --json");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("\"F\": [2.2374999999999998, -0.90125000000000011]"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("[3.1875, 7.5, 0.59999999999999998, 0.40000000000000002]"), std::string::npos) << r.out;
  const auto b = run_cli("eval --g \"v - sqrt(u)\" --box -2,-1,-0.01,0.01,0,0,0,0");
  ASSERT_EQ(b.status, 0) << b.err;
  EXPECT_NE(b.out.find("F2 in [-1.41"), std::string::npos) << b.out;  // both sides of the cut
}

TEST(ComplexCommandLine, SampleAndRenderTakeG) {
  const std::string csv = temp_path("g.csv"), png = temp_path("g.png");
  auto r = run_cli("sample --g \"u^2 - v^2 - 0.5\" --depth 12 --refine 0 -o " + csv);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(std::filesystem::exists(csv));
  r = run_cli("render --g \"exp(v) - u\" --transfer \"arg(u)\" --depth 12 --refine 0 --size 64x64 -o " + png);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(std::filesystem::exists(png));
  std::filesystem::remove(csv);
  std::filesystem::remove(png);
}

TEST(ComplexCommandLine, BadComplexInputExitsTwo) {
  const std::string out = temp_path("bad.csv");
  struct Bad {
    std::string args, says;
  };
  for (const Bad& b : {Bad{"sample --g \"v^2 - u^3 +\" -o " + out, "column 12"},
                       Bad{"sample --g \"u - v, u + v\" -o " + out, "one equation"},
                       Bad{"sample --f \"x, y\" --g \"u - v\" -o " + out, "--g"},
                       Bad{"render --f \"x, y\" --g \"u - v\" -o " + out + ".png", "one way"},
                       Bad{"sample --f \"x - u, y\" -o " + out, "--g"},
                       Bad{"eval --g \"u^2\" --at 1,2", "4 coordinates"},
                       Bad{"render --preset a --transfer \"u^2\" -o " + out + ".png", "complex values"}}) {
    const auto r = run_cli(b.args);
    EXPECT_EQ(r.status, 2) << b.args << "\n" << r.err;
    EXPECT_NE(r.err.find(b.says), std::string::npos) << b.args << "\n" << r.err;
    EXPECT_FALSE(std::filesystem::exists(out)) << b.args;
    EXPECT_FALSE(std::filesystem::exists(out + ".png")) << b.args;
  }
}

}  // namespace
