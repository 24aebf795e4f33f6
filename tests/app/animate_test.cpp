// `surf4 animate` end to end (frame counts, first and last frames equal `surf4 render` at the
// same zoom, MP4 through ffprobe, bad input, Ctrl-C; no banding in the GIF on a cyclic colormap).
// Its parts are tested with their modules: tests/core/view (paths, the fitted sequence zoom) and
// tests/core/io (the GIF encoder, output names).
#include <gtest/gtest.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "tests/support/cli_run.h"
#include "core/io/animation_io.h"
#include "core/os/process.h"
#include "core/io/image_io.h"
#include "gl/image_diff.h"


namespace {

namespace fs = std::filesystem;

using Result = surf4::test::CliResult;

Result run(const std::string& args, const std::string& env = "") { return surf4::test::run_cli(args, env); }

// A fresh, empty folder for one test.
std::string folder(const std::string& name) { return surf4::test::fresh_folder("animate_test", name); }

// The numbers of a JSON array field, e.g. "center": [a, b, c, d].
std::vector<double> json_array(const std::string& json, const std::string& key) {
  std::smatch m;
  EXPECT_TRUE(std::regex_search(json, m, std::regex("\"" + key + "\": \\[([^\\]]*)\\]"))) << key << " in " << json;
  std::vector<double> v;
  std::string body = m[1];
  for (std::size_t pos = 0; pos < body.size();) {
    std::size_t comma = body.find(',', pos);
    v.push_back(std::stod(body.substr(pos, comma - pos)));
    if (comma == std::string::npos) break;
    pos = comma + 1;
  }
  return v;
}

double json_number(const std::string& json, const std::string& key) {
  std::smatch m;
  EXPECT_TRUE(std::regex_search(json, m, std::regex("\"" + key + "\": ([-0-9.eE+]+)"))) << key << " in " << json;
  return std::stod(m[1]);
}

std::string join(const std::vector<double>& v) {
  std::string s;
  char buf[40];
  for (double x : v) {
    std::snprintf(buf, sizeof buf, "%.17g", x);
    s += (s.empty() ? "" : ",") + std::string(buf);
  }
  return s;
}

// Files in `dir` (recursively) named like a temporary (AtomicFile's ".<name>.tmp<pid>-<n>").
std::vector<std::string> temporaries(const std::string& dir) {
  std::vector<std::string> found;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.path().filename().string().find(".tmp") != std::string::npos) found.push_back(e.path().string());
  return found;
}

// Whether a file whose name starts with `prefix` is in `dir`.
bool has_file_starting(const std::string& dir, const std::string& prefix) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.path().filename().string().rfind(prefix, 0) == 0) return true;
  return false;
}

// Small and quick: about 7 k points.
const std::string kSurface = "--preset a --depth 16 --refine 1 --size 96x80";

TEST(AnimateCommand, SequenceHasNFramesAndItsEndsEqualRenderAtTheSameScale) {
  const std::string dir = folder("ends");
  const std::string from = "10,0,20,0,0,0", to = "40,90,0,30,0,10";
  Result r = run("animate " + kSurface + " --from " + from + " --to " + to + " --frames 5 -o " + dir + "/f_%04d.png --stats");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out.find('\n'), r.out.size() - 1) << "stdout must hold only the JSON object";
  for (int k = 0; k < 5; ++k) EXPECT_TRUE(fs::exists(dir + "/f_000" + std::to_string(k) + ".png")) << k;
  EXPECT_FALSE(fs::exists(dir + "/f_0005.png"));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 5);
  const std::vector<double> center = json_array(r.out, "center");
  ASSERT_EQ(center.size(), 4u);
  const double scale = json_number(r.out, "scale");
  EXPECT_GT(scale, 0.0);
  const std::string fixed = " --scale " + join({scale}) + " --center " + join(center);
  ASSERT_EQ(run("render " + kSurface + " --angles " + from + fixed + " -o " + dir + "/r_first.png").status, 0);
  ASSERT_EQ(run("render " + kSurface + " --angles " + to + fixed + " -o " + dir + "/r_last.png").status, 0);
  // Frames are drawn from render's own per-scene preparation (prepare_scene), so at the same
  // scale and centre they are render's pixels, bit for bit.
  const surf4::Image a0 = surf4::read_image(dir + "/f_0000.png"), r0 = surf4::read_image(dir + "/r_first.png");
  const surf4::Image a4 = surf4::read_image(dir + "/f_0004.png"), r4 = surf4::read_image(dir + "/r_last.png");
  EXPECT_EQ(a0.width, 96);
  EXPECT_EQ(a0.height, 80);
  EXPECT_EQ(a0.rgba8, r0.rgba8) << "first frame differs from surf4 render at --from";
  EXPECT_EQ(a4.rgba8, r4.rgba8) << "last frame differs from surf4 render at --to";
  EXPECT_NE(a0.rgba8, a4.rgba8);
  // Not a blank image: the surface is there.
  std::size_t lit = 0;
  for (std::size_t i = 0; i < a0.pixels(); ++i) lit += a0.rgba8[4 * i] + a0.rgba8[4 * i + 1] + a0.rgba8[4 * i + 2] > 0;
  EXPECT_GT(lit, a0.pixels() / 10);
}

// The GL path draws every frame in one context, in order. Its frames are the raster frames
// within the GL suite's tolerance, and no channel is off by more than one 8-bit step (llvmpipe
// rounds an odd shading value differently now and then: 1 pixel of 7680 in frame 1 here).
TEST(AnimateCommand, GlBackendFramesEqualTheSplattersFrames) {
  const std::string dir = folder("gl");
  // Background alpha 0: alpha > 0 marks the pixels a point reached (coverage).
  const std::string common = kSurface + " --from 0,0,0,0,0,0 --to 30,60,0,20,0,0 --frames 3 --background 0,0,0,0";
  Result r = run("animate " + common + " --backend gl -o " + dir + "/g_%04d.png");
  ASSERT_EQ(r.status, 0) << r.err;
  ASSERT_EQ(run("animate " + common + " -o " + dir + "/c_%04d.png").status, 0);
  for (int k = 0; k < 3; ++k) {
    const surf4::Image g = surf4::read_image(dir + "/g_000" + std::to_string(k) + ".png");
    const surf4::Image c = surf4::read_image(dir + "/c_000" + std::to_string(k) + ".png");
    ASSERT_EQ(g.width, c.width);
    ASSERT_EQ(g.height, c.height);
    const surf4::ImageComparison d = surf4::compare_images(g, c);
    EXPECT_TRUE(surf4::within(d)) << "frame " << k << ": mean error " << d.mean_error * 255 << "/255";
    EXPECT_EQ(d.share_over_1, 0.0) << "frame " << k;
    EXPECT_EQ(d.coverage_mismatch, 0u) << "frame " << k;
    EXPECT_GT(d.lit_a, g.pixels() / 10) << "frame " << k << " is (nearly) blank";
  }
}

TEST(AnimateCommand, GifHasNFramesCloseToTheRenderedOnesWithoutBanding) {
  const std::string dir = folder("gif");
  const std::string common = kSurface + " --from 0,0,0,0,0,0 --to 0,60,0,0,0,0 --frames 4 --colormap twilight";
  ASSERT_EQ(run("animate " + common + " -o " + dir + "/a.gif").status, 0);
  ASSERT_EQ(run("animate " + common + " -o " + dir + "/p_%02d.png").status, 0);
  EXPECT_EQ(temporaries(dir), std::vector<std::string>{});
  const std::vector<surf4::Image> frames = surf4::read_animation_frames(dir + "/a.gif");
  ASSERT_EQ(frames.size(), 4u);
  for (int k = 0; k < 4; ++k) {
    const surf4::Image png = surf4::read_image(dir + "/p_0" + std::to_string(k) + ".png");
    const surf4::Image& gif = frames[k];
    ASSERT_EQ(gif.width, png.width);
    ASSERT_EQ(gif.height, png.height);
    // Dither noise averages out over a 5x5 box; a band (a contour where a smooth ramp jumps
    // between palette entries) does not. OpenImageIO 2.4's own GIF writer scores about 67/255
    // on a render of preset c; ours about 7.
    double sum = 0, worst = 0;
    for (int y = 0; y < png.height; ++y)
      for (int x = 0; x < png.width; ++x)
        for (int c = 0; c < 3; ++c) sum += std::abs(gif.channel(x, y, c) - png.channel(x, y, c));
    for (int y = 2; y + 2 < png.height; ++y)
      for (int x = 2; x + 2 < png.width; ++x)
        for (int c = 0; c < 3; ++c) {
          double s = 0;
          for (int dy = -2; dy <= 2; ++dy)
            for (int dx = -2; dx <= 2; ++dx) s += gif.channel(x + dx, y + dy, c) - png.channel(x + dx, y + dy, c);
          worst = std::max(worst, std::abs(s) / 25);
        }
    EXPECT_LT(sum / (3.0 * png.pixels()), 3.0 / 255) << "frame " << k;
    EXPECT_LT(worst, 16.0 / 255) << "frame " << k;
  }
}

TEST(AnimateCommand, Mp4HasNFramesWhenFfmpegIsInstalled) {
  if (surf4::find_program("ffmpeg").empty() || surf4::find_program("ffprobe").empty())
    GTEST_SKIP() << "ffmpeg/ffprobe not installed (Debian package ffmpeg): MP4 output not tested";
  const std::string dir = folder("mp4");
  // An odd size: the writer pads to even for yuv420p.
  Result r = run("animate --preset a --depth 16 --refine 1 --size 95x71 --to 0,45,0,0,0,0 --frames 7 --fps 24 -o " + dir + "/a.mp4");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(temporaries(dir), std::vector<std::string>{});
  FILE* p = popen(("ffprobe -v error -count_frames -select_streams v:0 -show_entries "
                   "stream=codec_name,pix_fmt,width,height,nb_read_frames -of csv=p=0 " + dir + "/a.mp4").c_str(), "r");
  char buf[256] = {0};
  const size_t n = fread(buf, 1, sizeof buf - 1, p);
  pclose(p);
  EXPECT_EQ(std::string(buf, n), "h264,96,72,yuv420p,7\n");
}

TEST(AnimateCommand, BadInputExitsTwoAndWritesNothing) {
  const std::string dir = folder("bad");
  struct Case {
    std::string args, message;
  };
  const std::vector<Case> cases = {
      {"--to 0,90,0,0,0,0 --frames 0 -o " + dir + "/a.gif", "--frames 0"},
      {"--to 0,90,0,0,0 --frames 3 -o " + dir + "/a.gif", "expected 6"},
      {"--from 1,2,3,4,5 --to 0,90,0,0,0,0 -o " + dir + "/a.gif", "--from"},
      {"--to 0,90,0,0,0,0 -o " + dir + "/a.avi", "unknown animation format"},
      {"--to 0,90,0,0,0,0 -o " + dir + "/a.png", "frame-number field"},
      {"--to 0,90,0,0,0,0 -o " + dir + "/a_%d_%d.png", "two number fields"},
      {"--to 0,90,0,0,0,0 --fps 60 -o " + dir + "/a.gif", "--fps 50 or less"},
      {"--path \"0,0,0,0,0,0\" -o " + dir + "/a.gif", "at least two keyframes"},
      {"--path \"0,0,0,0,0,0; 1,2\" -o " + dir + "/a.gif", "keyframe 2"},
      {"--path \"0,0,0,0,0,0; 1,2,3,4,5,6\" --to 0,90,0,0,0,0 -o " + dir + "/a.gif", "not both"},
      {"-o " + dir + "/a.gif", "--to"},
      {"--to 0,90,0,0,0,0 --backend gl --gl-context vulkan -o " + dir + "/a.gif", "--gl-context 'vulkan'"},
  };
  for (const Case& c : cases) {
    Result r = run("animate " + kSurface + " " + c.args);
    EXPECT_EQ(r.status, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.args << "\n" << r.err;
  }
  // ffmpeg absent: an empty PATH hides it (the binary is named by its full path).
  Result r = run("animate " + kSurface + " --to 0,90,0,0,0,0 -o " + dir + "/a.mp4", "env PATH=/nonexistent");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("Debian's ffmpeg package"), std::string::npos) << r.err;
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 0) << "bad input left files in " << dir;
}

// Starts surf4 with `args`, waits until a file named `prefix`... is in `dir`, sends SIGINT, and
// returns the status.
int interrupt_when(const std::vector<std::string>& args, const std::string& dir, const std::string& prefix) {
  const pid_t pid = surf4::test::start_cli(args);
  EXPECT_NE(pid, 0) << "surf4 could not be started";
  const auto t0 = std::chrono::steady_clock::now();
  while (!has_file_starting(dir, prefix) && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(60))
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  EXPECT_TRUE(has_file_starting(dir, prefix)) << dir << "/" << prefix << "... never appeared";
  kill(pid, SIGINT);
  int status = 0;
  waitpid(pid, &status, 0);
  return status;
}

TEST(AnimateCommand, CtrlCLeavesNoPartialOutput) {
  const std::string dir = folder("sigint");
  const std::vector<std::string> common = {"animate", "--preset", "a", "--depth", "16", "--refine", "1", "--size",
                                           "256x256", "--to", "0,90,0,0,0,0", "--frames", "2000"};
  std::vector<std::string> gif = common;
  gif.insert(gif.end(), {"-o", dir + "/a.gif"});
  int status = interrupt_when(gif, dir, ".a.gif.tmp");
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGINT) << status;
  std::vector<std::string> seq = common;
  seq.insert(seq.end(), {"-o", dir + "/frames/f_%04d.png"});
  status = interrupt_when(seq, dir + "/frames", ".f_0002.png.tmp");
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGINT) << status;
  if (!surf4::find_program("ffmpeg").empty()) {
    std::vector<std::string> mp4 = common;
    mp4.insert(mp4.end(), {"-o", dir + "/a.mp4"});
    status = interrupt_when(mp4, dir, ".a.mp4.tmp");
    EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGINT) << status;
  }
  std::vector<std::string> left;
  for (const auto& e : fs::recursive_directory_iterator(dir)) left.push_back(e.path().string());
  EXPECT_TRUE(left.empty()) << left.size() << " left, e.g. " << left.front();
}

}  // namespace
