// Hostile but fair input, end to end: every case is refused with exit status 2 and a message
// that names the problem (never a crash, a wrapped integer, a flood of bytes or a runaway
// allocation), and the extreme inputs that are valid run.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "tests/support/cli_run.h"

namespace {

namespace fs = std::filesystem;
using surf4::test::CliResult;
using surf4::test::run_cli;

std::string folder() {
  static const std::string f = surf4::test::fresh_folder("limits", "run");
  return f;
}
std::string path(const std::string& name) { return folder() + "/" + name; }

void write_text(const std::string& p, const std::string& text) {
  std::ofstream f(p, std::ios::binary);
  f << text;
}

TEST(InputLimits, SceneIntegersAreRangeCheckedNotWrapped) {
  struct Case {
    std::string line, key;
  };
  const std::vector<Case> cases = {
      {"[sampling]\ndepth = 4294967308", "sampling.depth"},   // 2^32 + 12 once ran at depth 12
      {"[sampling]\nrefine = -1", "sampling.refine"},
      {"[image]\nthreads = -3", "image.threads"},
      {"[image]\npoint_size = 4294967297", "image.point_size"},
      {"[view]\nwidth = 9223372036854775807", "view.width"},
  };
  for (const Case& c : cases) {
    write_text(path("s.toml"), "[surface]\npreset = \"a\"\n" + c.line + "\n");
    const CliResult r = run_cli("render --scene " + path("s.toml") + " -o " + path("s.png"));
    EXPECT_EQ(r.status, 2) << c.line << "\n" << r.err;
    EXPECT_NE(r.err.find(c.key), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("out of range"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(path("s.png")));
  }
}

TEST(InputLimits, UnknownCommandIsNamed) {
  const CliResult r = run_cli("frobnicate");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("unknown command 'frobnicate'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("render"), std::string::npos) << r.err;
}

TEST(InputLimits, RenderingCommandsNeedASurface) {
  // A one-component map is a 3-manifold: sample takes it, the renderers refuse it up front.
  for (const std::string& cmd : std::vector<std::string>{"render -o " + path("r.png"), "diff -o " + path("d.png"),
                                "animate --frames 2 -o " + path("a.gif"), "profile --depths 8:8:2 --refines 0:0 -o " + path("p.csv")}) {
    const CliResult r = run_cli(cmd + " --f \"x^2 + y^2 + z^2 + w^2 - 1\" --depth 8");
    EXPECT_EQ(r.status, 2) << cmd << "\n" << r.err;
    EXPECT_NE(r.err.find("F needs 2 components"), std::string::npos) << cmd << ": " << r.err;
  }
  EXPECT_EQ(run_cli("sample --f \"x^2 + y^2 + z^2 + w^2 - 1\" --depth 8 --refine 0 -o " + path("s.ply")).status, 0);
}

TEST(InputLimits, MessagesEscapeBytesAndCutLongValues) {
  const CliResult bytes = run_cli("sample --f \"$(printf 'x\\031, y')\" -o " + path("b.ply"));
  EXPECT_EQ(bytes.status, 2);
  EXPECT_NE(bytes.err.find("'\\x19'"), std::string::npos) << bytes.err;  // hex, not '\x25'
  // A 2 MB expression with a fault at its end: the message shows a window around it.
  write_text(path("long.toml"), "[surface]\nf = \"" + std::string(2'000'000, 'x').replace(0, 1, "y") + " +, x\"\n");
  const CliResult longer = run_cli("render --scene " + path("long.toml") + " -o " + path("l.png"));
  EXPECT_EQ(longer.status, 2);
  EXPECT_LT(longer.err.size(), 2000u) << longer.err.substr(0, 300);
  EXPECT_NE(longer.err.find("..."), std::string::npos) << longer.err.substr(0, 300);
}

TEST(InputLimits, PointReadersStopAtEndlessOrBinaryInput) {
  // /dev/zero under a .csv name once grew to 2.3 GB before std::bad_alloc.
  fs::remove(path("zero.csv"));
  fs::create_symlink("/dev/zero", path("zero.csv"));
  const CliResult zero = run_cli("render --points " + path("zero.csv") + " -o " + path("z.png"));
  EXPECT_EQ(zero.status, 2) << zero.err;
  EXPECT_NE(zero.err.find("longer than 1 MiB"), std::string::npos) << zero.err;
  std::string junk(4096, '\0');
  for (size_t i = 0; i < junk.size(); ++i) junk[i] = static_cast<char>((i * 131 + 7) & 0xff);
  write_text(path("junk.csv"), junk);
  const CliResult bin = run_cli("render --points " + path("junk.csv") + " -o " + path("j.png"));
  EXPECT_EQ(bin.status, 2) << bin.err;
  EXPECT_EQ(bin.err.find('\x01'), std::string::npos) << "raw bytes in the message";
  EXPECT_LT(bin.err.size(), 2000u);
}

TEST(InputLimits, ExtremeButValidNumbersRun) {
  // Thread counts beyond the machine are clamped, not a crash in oneTBB's arena.
  const CliResult threads = run_cli("sample --preset a --depth 12 --threads 10000000 --stats -o " + path("t.ply"));
  EXPECT_EQ(threads.status, 0) << threads.err;
  EXPECT_EQ(threads.err.find("TBB Warning"), std::string::npos) << threads.err;
  // A subnormal domain bound is a number, and a tiny domain samples.
  const CliResult tiny = run_cli("sample --f \"x - 1e-311, y\" --domain 0,1e-310 --depth 12 --refine 0 -o " + path("tiny.ply"));
  EXPECT_EQ(tiny.status, 0) << tiny.err;
  EXPECT_EQ(tiny.err.find("no points"), std::string::npos) << tiny.err;
  // A wide domain samples (F's terms are ~1e20 there); one wider than a double is refused.
  const CliResult wide = run_cli("sample --preset a --domain -1e10,1e10 --depth 16 --refine 0 -o " + path("wide.ply"));
  EXPECT_EQ(wide.status, 0) << wide.err;
  EXPECT_EQ(wide.err.find("no points"), std::string::npos) << wide.err;
  const CliResult huge = run_cli("sample --preset a --domain -1e308,1e308 -o " + path("huge.ply"));
  EXPECT_EQ(huge.status, 2);
  EXPECT_NE(huge.err.find("too wide"), std::string::npos) << huge.err;
}

TEST(InputLimits, WorkThatCannotFitIsRefusedBeforeItStarts) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "AddressSanitizer reserves terabytes of address space for its shadow: ulimit -v cannot apply";
#endif
  // Under ulimit -v 3 GB: 2000-odd leaves refined 8 times with --refine-keep would need ~40 GB.
  const CliResult r =
      run_cli("sample --preset a --depth 16 --refine 8 --refine-keep -o " + path("big.ply"), "ulimit -v 3000000;");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("does not fit"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("drop --refine-keep"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(path("big.ply")));
}

TEST(InputLimits, EvalExplainsNaturalDomains) {
  const CliResult at = run_cli("eval --f \"sqrt(x), y\" --at -1,0,0,0");
  EXPECT_EQ(at.status, 0);
  EXPECT_NE(at.out.find("F1 = nan"), std::string::npos) << at.out;
  EXPECT_EQ(at.out.find("-nan"), std::string::npos) << at.out;
  EXPECT_NE(at.err.find("not defined at this point"), std::string::npos) << at.err;
  const CliResult box = run_cli("eval --f \"sqrt(x), y\" --box -2,-1,0,1,0,1,0,1");
  EXPECT_EQ(box.status, 0);
  EXPECT_NE(box.out.find("F1 in empty"), std::string::npos) << box.out;
  EXPECT_NE(box.err.find("empty"), std::string::npos) << box.err;
  const CliResult pole = run_cli("eval --f \"1/x, y\" --box -1,1,0,1,0,1,0,1");
  EXPECT_NE(pole.err.find("division by 0"), std::string::npos) << pole.err;
  const CliResult three = run_cli("eval --f \"x, y, z\" --at 1,2,3");
  EXPECT_NE(three.out.find("]  (d/dx, d/dy, d/dz)\n"), std::string::npos) << three.out;
  EXPECT_EQ(three.out.find("d/dw"), std::string::npos) << three.out;
  const CliResult help = run_cli("eval --help");
  EXPECT_NE(help.out.find("Natural domains"), std::string::npos);
}

}  // namespace
