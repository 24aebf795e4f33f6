// `surf4 view` headless: the viewer under Xvfb, driven by real X input from xdotool (drags, keys,
// clicks) and by its --script replay. A screenshot is `surf4 render --scene` of the scene it
// writes; a keyboard quarter turn is render at the matching angles; a click picks the `over`
// winner; re-sampling in the background keeps frames coming; a bad transfer stays out of use;
// both uploads and the GL renderer in the window's context show render's frame; a drag's
// events are timed to the frame that shows them.
// Skipped, with a message, where Xvfb or xdotool is missing.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "core/io/image_io.h"
#include "core/scene/scene.h"
#include "core/view/view.h"
#include "gl/image_diff.h"
#include "pipeline/backend_suite.h"
#include "tests/support/cli_run.h"

#ifndef SURF4_VIEWER_WINDOW
#define SURF4_VIEWER_WINDOW 0
#endif

namespace {

namespace fs = std::filesystem;

bool have(const char* tool) { return std::system((std::string("command -v ") + tool + " >/dev/null 2>&1").c_str()) == 0; }

#define SKIP_WITHOUT_X()                                                                              \
  do {                                                                                                \
    if (!SURF4_VIEWER_WINDOW) GTEST_SKIP() << "surf4 was built without the viewer's window (GLFW, Dear ImGui)"; \
    if (!have("xvfb-run") || !have("Xvfb") || !have("xdotool"))                                       \
      GTEST_SKIP() << "needs Xvfb and xdotool (Debian xvfb, xdotool: scripts/setup)";                  \
  } while (0)

std::string read_file(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct Session {
  int status = -1;
  std::string out, err;
};

// Runs `surf4 view ARGS` in `dir` under a fresh Xvfb, waits for its first frame, then runs the
// shell lines `input` (xdotool commands; $W is the viewer's window) and waits for it to exit.
// `env`: assignments put before the command (VAR=value ...).
Session run_view(const std::string& dir, const std::string& args, const std::string& input, const std::string& env = "") {
  const std::string script = dir + "/session.sh";
  {
    std::ofstream s(script);
    s << "cd '" << dir << "'\n"
      << env << (env.empty() ? "" : " ") << SURF4_BINARY << " view " << args << " >out.txt 2>err.txt &\n"
      << "pid=$!\n"
      << "for i in $(seq 1 600); do grep -q 'surf4 view: ready' err.txt 2>/dev/null && break; kill -0 $pid 2>/dev/null || break; sleep 0.05; done\n"
      << "W=$(xdotool search --onlyvisible --name 'surf4 ' 2>/dev/null | head -n 1)\n"
      << input << "\n"
      << "for i in $(seq 1 600); do kill -0 $pid 2>/dev/null || break; sleep 0.05; done\n"
      << "kill $pid 2>/dev/null\n"
      << "wait $pid\n"
      << "echo $? >status.txt\n";
  }
  const std::string cmd = "xvfb-run -a -s '-screen 0 1280x1024x24' sh '" + script + "' >/dev/null 2>&1";
  Session r;
  // Two `xvfb-run -a` started at once (a parallel test run) may pick the same display, and
  // one X server then fails to start: a session that never ran is tried again.
  for (int attempt = 0; attempt < 3; ++attempt) {
    std::error_code ec;
    fs::remove(dir + "/status.txt", ec);
    (void)std::system(cmd.c_str());
    r.out = read_file(dir + "/out.txt");
    r.err = read_file(dir + "/err.txt");
    const std::string st = read_file(dir + "/status.txt");
    if (!st.empty()) r.status = std::stoi(st);
    if (!st.empty()) break;
  }
  return r;
}

surf4::Image load(const std::string& path) { return surf4::read_image(path); }

// Whether two images have the same size and the same bytes in every pixel.
bool same_pixels(const surf4::Image& a, const surf4::Image& b) {
  return a.width == b.width && a.height == b.height && a.rgba8 == b.rgba8 && !a.rgba8.empty();
}

// At angles 0 (not the preset's look), so that the tests' rotations start from the identity.
const char* kSurface = "--preset a --depth 18 --refine 1 --size 200x200 --threads 2 --angles 0,0,0,0,0,0";

TEST(ViewWindow, ADragThenCtrlSWritesAScreenshotThatRenderOfItsSceneReproducesExactly) {
  SKIP_WITHOUT_X();
  const std::string dir = surf4::test::fresh_folder("view_test", "drag");
  const Session s = run_view(dir, kSurface,
                             "xdotool mousemove --window $W 100 100 key Tab sleep 1 mousedown 1 sleep 0.1 "
                             "mousemove --window $W 130 110 sleep 0.1 mousemove --window $W 160 125 sleep 0.1 mouseup 1 sleep 0.3\n"
                             "xdotool keydown shift mousemove --window $W 100 100 mousedown 1 sleep 0.1 "
                             "mousemove --window $W 100 140 sleep 0.1 mouseup 1 keyup shift sleep 0.3\n"
                             "xdotool key ctrl+s sleep 0.5 key q");
  ASSERT_EQ(s.status, 0) << s.err;
  EXPECT_NE(s.out.find("surf4-view-0001.png surf4-view-0001.toml"), std::string::npos) << s.out;
  const surf4::Scene scene = surf4::read_scene(dir + "/surf4-view-0001.toml");
  double turned = 0;
  for (double a : scene.angles) turned += std::abs(a);
  EXPECT_GT(turned, 10) << "the drags turned the view";
  const surf4::test::CliResult r =
      surf4::test::run_cli("render --scene " + dir + "/surf4-view-0001.toml -o " + dir + "/render.png");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(same_pixels(load(dir + "/surf4-view-0001.png"), load(dir + "/render.png")));
}

TEST(ViewWindow, SixUpArrowStepsAreRenderAtAQuarterTurnInTheYZPlane) {
  SKIP_WITHOUT_X();
  const std::string dir = surf4::test::fresh_folder("view_test", "keys");
  const std::string view = std::string(kSurface) + " --scale 0.8 --center 0,0,0,0";
  const Session s = run_view(dir, view, "xdotool mousemove --window $W 150 150 key Up Up Up Up Up Up ctrl+s sleep 0.5 key q");
  ASSERT_EQ(s.status, 0) << s.err;
  const surf4::Scene scene = surf4::read_scene(dir + "/surf4-view-0001.toml");
  EXPECT_EQ(scene.angles, (surf4::SceneAngles{0, 0, 0, 0, 90, 0}));
  // Ryz(90) is th2 = 90 as well: the same matrix, the same image.
  const surf4::test::CliResult r = surf4::test::run_cli(
      "render --preset a --depth 18 --refine 1 --size 200x200 --threads 2 --scale 0.8 --center 0,0,0,0 --angles 0,90,0,0,0,0 -o " +
      dir + "/render.png");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(same_pixels(load(dir + "/surf4-view-0001.png"), load(dir + "/render.png")));
}

TEST(ViewWindow, APlaneViewKeyAndRSnapTheView) {
  SKIP_WITHOUT_X();
  const std::string dir = surf4::test::fresh_folder("view_test", "planes");
  const Session s = run_view(dir, std::string(kSurface) + " --stats",
                             "xdotool mousemove --window $W 150 150 key 6 ctrl+s sleep 0.5 key r ctrl+s sleep 0.5 key Escape");
  ASSERT_EQ(s.status, 0) << s.err;
  const surf4::Scene zw = surf4::read_scene(dir + "/surf4-view-0001.toml");
  const surf4::Mat4d R = surf4::view_rotation(zw.angles);
  EXPECT_NEAR(std::abs(R[0][2]), 1, 1e-9) << "screen X along z";
  EXPECT_NEAR(std::abs(R[1][3]), 1, 1e-9) << "screen Y along w";
  EXPECT_EQ(surf4::read_scene(dir + "/surf4-view-0002.toml").angles, (surf4::SceneAngles{}));
}

TEST(ViewWindow, AClickPicksThePointThatWinsThePixel) {
  SKIP_WITHOUT_X();
  const std::string dir = surf4::test::fresh_folder("view_test", "pick");
  const Session s = run_view(dir, std::string(kSurface) + " --splat point --composite over --scale 0.8 --center 0,0,0,0 --hide-panel",
                             "xdotool mousemove --window $W 100 100 click 1 sleep 0.3 key q");
  ASSERT_EQ(s.status, 0) << s.err;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(s.out, m, std::regex("pick 100 99: point (\\d+) at ([-0-9.e]+),([-0-9.e]+),([-0-9.e]+),([-0-9.e]+) \\|F\\| ([-0-9.e]+)")))
      << s.out;
  const std::size_t index = std::stoul(m[1]);
  const surf4::Vec4d p{std::stod(m[2]), std::stod(m[3]), std::stod(m[4]), std::stod(m[5])};
  EXPECT_LT(std::stod(m[6]), 1e-5) << "a point of S";
  // The same points, from the sampler, and the view the viewer drew: the picked point is the
  // last one (buffer order: what `over` draws on top) whose pixel is the clicked one.
  const surf4::test::CliResult r =
      surf4::test::run_cli("sample --preset a --depth 18 --refine 1 --threads 2 -o " + dir + "/points.csv");
  ASSERT_EQ(r.status, 0) << r.err;
  std::ifstream in(dir + "/points.csv");
  std::string line;
  std::getline(in, line);
  surf4::ViewSpec spec;
  spec.fit = false;
  spec.scale = 0.8;
  spec.width = spec.height = 200;
  const surf4::View view = surf4::resolve_view(spec);
  const auto ndc = view.ndc_scale();
  auto pixel_of = [&](const surf4::Vec4d& q) {
    const auto xy = view.project(q);
    return std::array<double, 2>{(xy[0] * ndc[0] + 1) * 100, (xy[1] * ndc[1] + 1) * 100};
  };
  const auto picked_pixel = pixel_of(p);
  EXPECT_NEAR(picked_pixel[0], 100.5, 0.51);
  EXPECT_NEAR(picked_pixel[1], 99.5, 0.51);
  std::size_t k = 0, later_inside = 0;
  bool found = false;
  while (std::getline(in, line)) {
    surf4::Vec4d q{};
    std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf", &q[0], &q[1], &q[2], &q[3]);
    if (k == index) found = std::abs(q[0] - p[0]) + std::abs(q[1] - p[1]) + std::abs(q[2] - p[2]) + std::abs(q[3] - p[3]) < 1e-6;
    const auto px = pixel_of(q);
    // Well inside the pixel (a margin for float rounding at its edges).
    if (k > index && px[0] > 100.01 && px[0] < 100.99 && px[1] > 99.01 && px[1] < 99.99) ++later_inside;
    ++k;
  }
  EXPECT_TRUE(found) << "point " << index << " of the sampler's order is the one reported";
  EXPECT_EQ(later_inside, 0u) << "no later point covers the pixel";
}

TEST(ViewWindow, ResamplingWhileSpinningKeepsFramesComingAndEndsWithTheNewPoints) {
  SKIP_WITHOUT_X();
  const std::string dir = surf4::test::fresh_folder("view_test", "resample");
  {
    std::ofstream sc(dir + "/script.txt");
    sc << "0.3 set --depth 19\n0.4 await\n1.0 quit\n";
  }
  const Session s =
      run_view(dir, std::string(kSurface) + " --spin --stats --boundary-distance box --script " + dir + "/script.txt", "");
  ASSERT_EQ(s.status, 0) << s.err;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(s.out, m, std::regex("\"frames\": (\\d+).*\"ms_frame_gap_max\": ([0-9.]+), \"points\": (\\d+), \"depth\": 19")))
      << s.out;
  EXPECT_GT(std::stoi(m[1]), 10);
  // 100 ms on a quiet machine; a loaded one (a parallel test run) stretches every frame, so the
  // bound grows with the run's own median frame.
  std::smatch f;
  ASSERT_TRUE(std::regex_search(s.out, f, std::regex("\"ms_frame_median\": ([0-9.]+)"))) << s.out;
  const double bound = std::max(100.0, 6 * std::stod(f[1]));
  EXPECT_LT(std::stod(m[2]), bound) << "no frame gap longer than " << bound << " ms while the points were re-sampled";
  const surf4::test::CliResult r = surf4::test::run_cli("sample --preset a --depth 19 --refine 1 --stats -o " + dir + "/p.ply");
  ASSERT_EQ(r.status, 0) << r.err;
  std::smatch n;
  ASSERT_TRUE(std::regex_search(r.out, n, std::regex("\"points\": (\\d+)"))) << r.out;
  EXPECT_EQ(m[3].str(), n[1].str()) << "the new point count";
}

TEST(ViewWindow, TheGpuCrossCheckRunsTheTwoBackendSuite) {
  SKIP_WITHOUT_X();
  const std::string dir = surf4::test::fresh_folder("view_test", "cross_check");
  {
    std::ofstream sc(dir + "/script.txt");
    sc << "0.1 cross-check\n0.2 await\n0.3 quit\n";
  }
  const Session s = run_view(dir, std::string(kSurface) + " --script " + dir + "/script.txt", "");
  ASSERT_EQ(s.status, 0) << s.err;
  const std::size_t n = surf4::backend_suite().size();
  EXPECT_NE(s.err.find("surf4 view: cross-check: all " + std::to_string(n) + " scenes PASS on llvmpipe"), std::string::npos)
      << s.err;
  EXPECT_NE(s.err.find("(OSMesa)"), std::string::npos) << "the viewer's --gl-context: " << s.err;
}

TEST(ViewWindow, WithTheGlBackendTheCrossCheckRunsOnTheWindowsDriver) {
  SKIP_WITHOUT_X();
  const std::string dir = surf4::test::fresh_folder("view_test", "cross_check_gl");
  std::ofstream(dir + "/script.txt") << "0.1 cross-check\n0.2 await\n0.3 quit\n";
  const Session s = run_view(dir, std::string(kSurface) + " --backend gl --stats --script " + dir + "/script.txt", "");
  ASSERT_EQ(s.status, 0) << s.err;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(s.out, m, std::regex("\"gl_renderer\": \"([^\"]+)\""))) << s.out;
  const std::size_t n = surf4::backend_suite().size();
  // The window's GL_RENDERER names the driver the suite ran on (GLX's llvmpipe here).
  const std::string pass = "surf4 view: cross-check: all " + std::to_string(n) + " scenes PASS on " + m[1].str();
  EXPECT_NE(s.err.find(pass), std::string::npos) << s.err;
  EXPECT_NE(s.err.find("(the window's driver)"), std::string::npos) << s.err;
}

TEST(ViewWindow, ATransferWithASyntaxErrorLeavesTheOldOneAndShowsTheCaret) {
  SKIP_WITHOUT_X();
  const std::string dir = surf4::test::fresh_folder("view_test", "transfer");
  {
    std::ofstream sc(dir + "/script.txt");
    sc << "0.1 transfer sqrt(x^2 + )\n0.3 quit\n";
  }
  const Session s = run_view(dir, std::string(kSurface) + " --stats --script " + dir + "/script.txt", "");
  ASSERT_EQ(s.status, 0) << s.err;
  EXPECT_NE(s.out.find("\"transfer\": \"atan2(y, x)\""), std::string::npos) << s.out;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(s.out, m, std::regex("\"transfer_error\": \"([^\"]+)\""))) << s.out;
  EXPECT_NE(m[1].str().find('^'), std::string::npos) << "the caret under the fault";
  EXPECT_EQ(s.err.find('^'), std::string::npos) << "not on stderr: " << s.err;
}

TEST(ViewWindow, ADomainThatCannotBeSampledIsReportedAndTheSceneKeepsThePointsOnScreen) {
  SKIP_WITHOUT_X();
  const std::string dir = surf4::test::fresh_folder("view_test", "domain");
  {
    std::ofstream sc(dir + "/script.txt");
    sc << "0.1 set --domain 2,-2\n0.2 await\n0.3 save\n0.4 await\n0.6 quit\n";
  }
  const Session s = run_view(dir, std::string(kSurface) + " --stats --script " + dir + "/script.txt", "");
  ASSERT_EQ(s.status, 0) << s.err;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(s.out, m, std::regex("\"sampling_error\": \"([^\"]+)\""))) << s.out;
  EXPECT_NE(m[1].str().find("domain"), std::string::npos) << m[1];
  EXPECT_EQ(surf4::read_scene(dir + "/surf4-view-0001.toml").domain, "-2,2");
  const surf4::test::CliResult r =
      surf4::test::run_cli("render --scene " + dir + "/surf4-view-0001.toml -o " + dir + "/render.png");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(same_pixels(load(dir + "/surf4-view-0001.png"), load(dir + "/render.png")));
}

TEST(ViewWindow, TheGlBackendsScreenshotMatchesRenderWithinTheGlTolerance) {
  SKIP_WITHOUT_X();
  const std::string dir = surf4::test::fresh_folder("view_test", "gl");
  const Session s = run_view(dir, std::string(kSurface) + " --backend gl --stats --hide-panel",
                             "xdotool mousemove --window $W 100 100 mousedown 1 sleep 0.1 mousemove --window $W 140 120 "
                             "sleep 0.1 mouseup 1 sleep 0.3 key ctrl+s sleep 0.5 key q");
  ASSERT_EQ(s.status, 0) << s.err;
  EXPECT_NE(s.out.find("\"backend\": \"gl\""), std::string::npos) << s.out;
  const surf4::test::CliResult r =
      surf4::test::run_cli("render --scene " + dir + "/surf4-view-0001.toml -o " + dir + "/render.png");
  ASSERT_EQ(r.status, 0) << r.err;
  const surf4::ImageComparison c = surf4::compare_images(load(dir + "/surf4-view-0001.png"), load(dir + "/render.png"));
  EXPECT_TRUE(surf4::within(c));
}

// The window's pixels (the back buffer, panel hidden) against the screenshot, RGB only: the
// window has no alpha of its own.
bool same_rgb(const surf4::Image& a, const surf4::Image& b) {
  if (a.width != b.width || a.height != b.height || a.rgba8.empty() || a.rgba8.size() != b.rgba8.size()) return false;
  for (std::size_t k = 0; k < a.rgba8.size(); ++k)
    if (k % 4 != 3 && a.rgba8[k] != b.rgba8[k]) return false;
  return true;
}

const char* kStill = "0.3 await\n0.4 capture window.png\n0.5 save\n0.6 await\n0.8 quit\n";

TEST(ViewWindow, BothUploadsPutTheSplattersFrameOnScreenUnchanged) {
  SKIP_WITHOUT_X();
  for (const std::string upload : {"pbo", "persistent"}) {
    const std::string dir = surf4::test::fresh_folder("view_test", "upload_" + upload);
    std::ofstream(dir + "/script.txt") << kStill;
    const Session s = run_view(dir, std::string(kSurface) + " --splat point --composite over --hide-panel --stats --upload " + upload +
                                        " --script " + dir + "/script.txt", "");
    ASSERT_EQ(s.status, 0) << s.err;
    EXPECT_NE(s.out.find("\"upload\": \"" + upload + "\""), std::string::npos) << s.out;
    EXPECT_TRUE(same_rgb(load(dir + "/window.png"), load(dir + "/surf4-view-0001.png"))) << upload;
  }
}

TEST(ViewWindow, SwitchingSurfelsToPointSplatsDrawsEveryPointAsRenderDoes) {
  SKIP_WITHOUT_X();
  // Surfels (the default) leave out the points that refinement moved beyond the domain; point
  // splats draw them all. After the switch the viewer's screenshot is render's image of its scene.
  const std::string dir = surf4::test::fresh_folder("view_test", "splat_switch");
  {
    std::ofstream sc(dir + "/script.txt");
    sc << "0.1 await\n0.2 set --splat point\n0.3 set --composite over\n0.4 await\n0.5 capture window.png\n0.6 save\n"
          "0.7 await\n0.9 quit\n";
  }
  const Session s = run_view(dir, std::string(kSurface) + " --hide-panel --script " + dir + "/script.txt", "");
  ASSERT_EQ(s.status, 0) << s.err;
  EXPECT_EQ(surf4::read_scene(dir + "/surf4-view-0001.toml").splat, surf4::SplatMode::Point);
  const surf4::test::CliResult r =
      surf4::test::run_cli("render --scene " + dir + "/surf4-view-0001.toml -o " + dir + "/render.png");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(same_pixels(load(dir + "/surf4-view-0001.png"), load(dir + "/render.png")));
  // What the window shows: the points the viewer holds (8 % of this sample lie beyond the domain).
  EXPECT_TRUE(same_rgb(load(dir + "/window.png"), load(dir + "/render.png")));
}

TEST(ViewWindow, TheGlBackendDrawsInTheWindowsContextWhatRenderDraws) {
  SKIP_WITHOUT_X();
  const std::string dir = surf4::test::fresh_folder("view_test", "gl_direct");
  std::ofstream(dir + "/script.txt") << kStill;
  const Session s = run_view(dir, std::string(kSurface) + " --backend gl --splat point --composite over --hide-panel --stats --script " +
                                      dir + "/script.txt", "");
  ASSERT_EQ(s.status, 0) << s.err;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(s.out, m, std::regex("\"frames\": (\\d+).*\"frames_direct\": (\\d+)"))) << s.out;
  EXPECT_GT(std::stoi(m[2]), 0) << "frames blitted from the GL renderer's framebuffer, with no read-back";
  EXPECT_EQ(m[1].str(), m[2].str()) << "every frame of point splats under over";
  // The window's frame against render's screenshot of the same scene (OSMesa), GL tolerance.
  surf4::Image window = load(dir + "/window.png");
  const surf4::Image saved = load(dir + "/surf4-view-0001.png");
  ASSERT_EQ(window.rgba8.size(), saved.rgba8.size());
  for (std::size_t k = 3; k < window.rgba8.size(); k += 4) window.rgba8[k] = saved.rgba8[k];
  EXPECT_TRUE(surf4::within(surf4::compare_images(window, saved)));
}

TEST(ViewWindow, ADragReportsItsLatencyFromEachEventToTheFrameOnScreen) {
  SKIP_WITHOUT_X();
  const std::string dir = surf4::test::fresh_folder("view_test", "latency");
  const Session s = run_view(dir, std::string(kSurface) + " --stats --hide-panel",
                             "xdotool mousemove --window $W 100 100 mousedown 1 sleep 0.1 mousemove --window $W 120 100 sleep 0.1 "
                             "mousemove --window $W 140 110 sleep 0.1 mousemove --window $W 160 120 sleep 0.1 mouseup 1 sleep 0.3 key q");
  ASSERT_EQ(s.status, 0) << s.err;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(s.out, m, std::regex("\"ms_latency_median\": ([0-9.]+), \"ms_latency_max\": ([0-9.]+), "
                                                     "\"ms_latency_bound_median\": ([0-9.]+), \"ms_latency_bound_max\": ([0-9.]+), "
                                                     "\"latency_events\": (\\d+)")))
      << s.out;
  // Three motion events that turned the view (the first, at the press, moves less than the
  // drag threshold), each timed once.
  EXPECT_GE(std::stoi(m[5]), 3);
  const double median = std::stod(m[1]), max = std::stod(m[2]), bound_median = std::stod(m[3]), bound_max = std::stod(m[4]);
  EXPECT_GT(median, 0);
  EXPECT_LE(median, max);
  EXPECT_GE(bound_median, median) << "the bound starts no later than the delivery";
  EXPECT_GE(bound_max, max);
  EXPECT_LT(max, 2000) << "a frame reflects each event soon";
}

// Mesa's overrides stand for a driver that has no 4.5 context, or no buffer storage either
// (Xvfb's GLX is Mesa's).
TEST(ViewWindow, WithoutOpenGL45TheGlBackendIsRefusedAndTheSplatterFallsBackToThePixelBuffer) {
  SKIP_WITHOUT_X();
  const std::string dir = surf4::test::fresh_folder("view_test", "gl33");
  std::ofstream(dir + "/script.txt") << "0.2 quit\n";
  const std::string args = std::string(kSurface) + " --stats --script " + dir + "/script.txt";
  const Session gl = run_view(dir, args + " --backend gl", "", "MESA_GL_VERSION_OVERRIDE=3.3");
  EXPECT_EQ(gl.status, 2) << gl.err;
  EXPECT_NE(gl.err.find("gives no OpenGL 4.5 core context"), std::string::npos) << gl.err;
  EXPECT_NE(gl.err.find("use --backend raster"), std::string::npos) << gl.err;
  const Session raster = run_view(dir, args, "", "MESA_GL_VERSION_OVERRIDE=3.3 MESA_EXTENSION_OVERRIDE=-GL_ARB_buffer_storage");
  ASSERT_EQ(raster.status, 0) << raster.err;
  EXPECT_NE(raster.out.find("\"upload\": \"pbo\", \"window_gl\": \"3.3\""), std::string::npos) << raster.out;
}

TEST(ViewWindow, WithoutADisplayViewExitsTwoAndSaysSo) {
  if (!SURF4_VIEWER_WINDOW) {
    const surf4::test::CliResult r = surf4::test::run_cli("view --preset a");
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.err.find("built without the window libraries"), std::string::npos) << r.err;
    return;
  }
  const surf4::test::CliResult r = surf4::test::run_cli("view --preset a", "env -u DISPLAY -u WAYLAND_DISPLAY");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("no display (set DISPLAY or use surf4 render)"), std::string::npos) << r.err;
}

}  // namespace
