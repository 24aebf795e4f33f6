// The command line is built for the command named on it alone (app/main.cpp): `surf4 --help`
// still lists every command with its summary, each command's --help shows its own options and
// its examples, and each command still refuses another command's options.
#include <gtest/gtest.h>

#include <string>

#include "tests/support/cli_run.h"

namespace {

using surf4::test::CliResult;
using surf4::test::run_cli;

TEST(CommandTree, TheTopLevelHelpListsEveryCommandWithItsSummary) {
  const CliResult r = run_cli("--help");
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* line : {"sample                      sample S = F^-1(0,0) into a point file",
                           "render                      sample (or read) S and render it",
                           "animate                     render the kaleidoscope", "diff                        render with both backends",
                           "view                        open S in a window", "presets                     list the gallery's surfaces",
                           "profile                     measure the refinement-versus-depth trade-off",
                           "demo                        render the whole gallery", "eval                        evaluate F and its Jacobian"})
    EXPECT_NE(r.out.find(line), std::string::npos) << line << "\n" << r.out;
  // The summaries only: no command's options or examples.
  EXPECT_EQ(r.out.find("--colorbar"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("--depth"), std::string::npos) << r.out;
}

TEST(CommandTree, EachCommandsHelpShowsItsOwnOptionsAndExamples) {
  const CliResult render = run_cli("render --help");
  ASSERT_EQ(render.status, 0) << render.err;
  EXPECT_NE(render.out.find("--colorbar"), std::string::npos);
  EXPECT_NE(render.out.find("--boundary-distance"), std::string::npos);
  EXPECT_NE(render.out.find("sample (or read) S and render it"), std::string::npos);  // the summary heads it
  const CliResult eval = run_cli("eval --help");
  ASSERT_EQ(eval.status, 0) << eval.err;
  EXPECT_NE(eval.out.find("--at"), std::string::npos);
  EXPECT_EQ(eval.out.find("--colorbar"), std::string::npos);
}

TEST(CommandTree, ACommandRefusesAnotherCommandsOption) {
  const CliResult r = run_cli("sample --preset a --colorbar -o x.csv");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--colorbar"), std::string::npos) << r.err;
  const CliResult top = run_cli("--colorbar");
  EXPECT_EQ(top.status, 2);
}

}  // namespace
