// What every command promises about its output files, end to end: a full disk, a signal or a
// second writer never leaves a truncated file, a temporary, or a destroyed old file; symlinks
// stay; names that collide are refused before any work; a failed write to stdout is a failure.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "core/io/animation_io.h"
#include "core/os/process.h"
#include "core/io/image_io.h"
#include "core/io/point_io.h"
#include "tests/support/cli_run.h"


namespace {

namespace fs = std::filesystem;
using surf4::test::CliResult;

CliResult run(const std::string& args) { return surf4::test::run_cli(args); }
std::string folder(const std::string& name) { return surf4::test::fresh_folder("output_safety", name); }

const std::string kSmall = "--preset d --depth 14 --refine 1 --size 64x64";
const std::string kTiny = "--preset d --depth 12 --refine 0 --size 16x16";
// About 37 KB as a PNG: more than the room left on the full disk below.
// Point splats: their speckle makes images and videos that do not compress below what the
// small filesystem holds (smooth surfel frames made an MP4 that fitted).
const std::string kBig = "--preset a --depth 16 --refine 1 --size 384x384 --splat point --composite over";

std::string read_all(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Names in `dir` (recursively) that look like a temporary of any writer surf4 ever had.
std::vector<std::string> temporaries(const std::string& dir) {
  std::vector<std::string> found;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name.find(".tmp") != std::string::npos || name.ends_with(".dat") || name.ends_with(".gp")) found.push_back(e.path().string());
  }
  return found;
}

bool has_file_starting(const std::string& dir, const std::string& prefix) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.path().filename().string().rfind(prefix, 0) == 0) return true;
  return false;
}

pid_t start(const std::vector<std::string>& args) {
  const pid_t pid = surf4::test::start_cli(args);
  EXPECT_NE(pid, 0) << "surf4 could not be started";
  return pid;
}

int wait_status(pid_t pid) {
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return status;
}

// Sends `sig` as soon as a file whose name starts with `prefix` appears in `dir` (the output's
// temporary: the command is writing), and returns the exit status.
int signal_while_writing(const std::vector<std::string>& args, const std::string& dir, const std::string& prefix, int sig) {
  const pid_t pid = start(args);
  const auto t0 = std::chrono::steady_clock::now();
  bool seen = false;
  while (!(seen = has_file_starting(dir, prefix)) && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(60)) {
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) {
      ADD_FAILURE() << "surf4 ended (status " << status << ") before its temporary " << prefix << "* appeared";
      return status;
    }
    std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
  EXPECT_TRUE(seen) << prefix << "* never appeared in " << dir;
  kill(pid, sig);
  return wait_status(pid);
}

// A 64 KiB tmpfs, as root; a skip elsewhere.
class FullDisk {
 public:
  explicit FullDisk(const std::string& dir) : dir_(dir) {
    if (::geteuid() != 0) {
      why_ = "not root: cannot mount a small tmpfs to fill";
      return;
    }
    if (::mount("tmpfs", dir.c_str(), "tmpfs", 0, "size=64k") != 0) {
      why_ = std::string("cannot mount a tmpfs: ") + std::strerror(errno);
      return;
    }
    mounted_ = true;
  }
  ~FullDisk() {
    if (mounted_) ::umount2(dir_.c_str(), MNT_DETACH);
  }
  bool mounted() const { return mounted_; }
  const std::string& why() const { return why_; }
  // Fills the file system, then frees `room` bytes of it.
  void fill_leaving(std::size_t room) {
    const std::string filler = dir_ + "/filler";
    const int fd = ::open(filler.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ASSERT_GE(fd, 0);
    const std::vector<char> block(4096, 'f');
    while (::write(fd, block.data(), block.size()) > 0) {
    }
    ASSERT_EQ(errno, ENOSPC);
    const off_t size = ::lseek(fd, 0, SEEK_END);
    ASSERT_EQ(::ftruncate(fd, size > static_cast<off_t>(room) ? size - static_cast<off_t>(room) : 0), 0);
    ::close(fd);
  }

 private:
  std::string dir_, why_;
  bool mounted_ = false;
};

TEST(OutputSafety, FullDiskKeepsTheOldFileAndExitsOne) {
  const std::string dir = folder("full");
  const std::string small = dir + "/small";
  fs::create_directories(small);
  FullDisk disk(small);
  if (!disk.mounted()) GTEST_SKIP() << disk.why();
  ASSERT_EQ(run("render " + kTiny + " -o " + small + "/keep.png").status, 0);
  ASSERT_EQ(run("sample --preset a --depth 8 --refine 0 -o " + small + "/keep.ply").status, 0);
  const std::string png = read_all(small + "/keep.png"), ply = read_all(small + "/keep.ply");
  disk.fill_leaving(16 * 1024);
  struct Case {
    std::string args, file;
    bool says_why = true;  // the message carries strerror (ffmpeg prints its own instead)
  };
  std::vector<Case> cases = {
      {"render " + kBig + " -o " + small + "/keep.png", "keep.png"},
      {"render " + kBig + " -o " + small + "/new.exr", "new.exr"},
      {"sample --preset a --depth 16 --refine 1 -o " + small + "/keep.ply", "keep.ply"},
      {"animate " + kBig + " --to 0,90,0,0,0,0 --frames 3 -o " + small + "/f_%d.png", "f_"},
      {"animate " + kBig + " --to 0,90,0,0,0,0 --frames 3 -o " + small + "/a.gif", "a.gif"},
      {"demo -o " + small + "/gallery --only a --depth 16 --refine 1 --size 384x384", "gallery/"},
  };
  if (!surf4::find_program("gnuplot").empty())
    cases.push_back({"profile --preset d --depths 8:8 --refines 0:0 --size 64x64 -o " + small + "/p.csv --plot " + small + "/p.png", "p."});
  if (!surf4::find_program("ffmpeg").empty())
    cases.push_back({"animate " + kBig + " --to 0,90,0,0,0,0 --frames 3 -o " + small + "/a.mp4", "a.mp4", false});
  for (const Case& c : cases) {
    const CliResult r = run(c.args);
    EXPECT_EQ(r.status, 1) << c.args << "\n" << r.err;
    if (c.says_why) {
      EXPECT_NE(r.err.find("No space left on device"), std::string::npos) << c.args << "\n" << r.err;
    }
    EXPECT_NE(r.err.find(small + "/" + c.file), std::string::npos) << "the message names the file\n" << r.err;
    EXPECT_EQ(temporaries(small), std::vector<std::string>{}) << c.args;
  }
  EXPECT_TRUE(read_all(small + "/keep.png") == png) << "the old image is intact";
  EXPECT_TRUE(read_all(small + "/keep.ply") == ply) << "the old point file is intact";
  for (const char* absent : {"new.exr", "f_0.png", "a.gif", "a.mp4", "gallery/a.png", "gallery/index.png", "p.csv", "p.png"})
    EXPECT_FALSE(fs::exists(small + "/" + absent)) << absent;
}

TEST(OutputSafety, SignalsWhileWritingLeaveNoTemporaryAndKeepTheOldFile) {
  const std::string dir = folder("signal");
  ASSERT_EQ(run("sample --preset a --depth 8 --refine 0 -o " + dir + "/x.csv").status, 0);
  const std::string old_points = read_all(dir + "/x.csv");
  // About 47 MB of CSV: the writing takes a good part of a second.
  for (int sig : {SIGTERM, SIGINT}) {
    const int status = signal_while_writing({"sample", "--preset", "a", "--depth", "22", "--refine", "2", "-o", dir + "/x.csv"},
                                            dir, ".x.csv.tmp", sig);
    EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == sig) << "status " << status;
    EXPECT_EQ(temporaries(dir), std::vector<std::string>{});
    EXPECT_TRUE(read_all(dir + "/x.csv") == old_points);
  }
  // A sequence: frames of an earlier run stay as they were, no new frame lands.
  ASSERT_EQ(run("render " + kSmall + " -o " + dir + "/f_0000.png").status, 0);
  const std::string old_frame = read_all(dir + "/f_0000.png");
  const int status = signal_while_writing({"animate", "--preset", "a", "--depth", "16", "--refine", "1", "--size", "128x128",
                                           "--to", "0,90,0,0,0,0", "--frames", "2000", "-o", dir + "/f_%04d.png"},
                                          dir, ".f_0001.png.tmp", SIGTERM);
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGTERM) << "status " << status;
  EXPECT_EQ(temporaries(dir), std::vector<std::string>{});
  EXPECT_TRUE(read_all(dir + "/f_0000.png") == old_frame);
  EXPECT_FALSE(fs::exists(dir + "/f_0001.png"));
}

TEST(OutputSafety, ConcurrentWritersLeaveOneCompleteFile) {
  const std::string dir = folder("concurrent");
  for (int round = 0; round < 2; ++round) {
    const std::string exr = dir + "/x.exr", gif = dir + "/x.gif";
    const std::vector<std::string> render = {"render", "--preset", "d", "--depth", "14", "--refine", "1", "--size", "192x192",
                                             "--boundary-distance", "box", "-o", exr};
    const std::vector<std::string> animate = {"animate", "--preset", "d", "--depth", "12", "--refine", "1", "--size", "64x64",
                                              "--boundary-distance", "box", "--to", "0,90,0,0,0,0", "--frames", "12", "-o", gif};
    const pid_t a = start(render), b = start(render), c = start(animate), d = start(animate);
    for (pid_t p : {a, b, c, d}) {
      const int st = wait_status(p);
      EXPECT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0) << "round " << round << ", status " << st;
    }
    if (round == 0 && !surf4::find_program("ffmpeg").empty() && !surf4::find_program("ffprobe").empty()) {
      // Two ffmpeg children writing one name: each has its own temporary.
      std::vector<std::string> mp4 = animate;
      mp4.back() = dir + "/x.mp4";
      const pid_t e = start(mp4), f = start(mp4);
      for (pid_t p : {e, f}) EXPECT_EQ(wait_status(p), 0);
      FILE* probe = popen(("ffprobe -v error -count_frames -select_streams v:0 -show_entries stream=nb_read_frames -of csv=p=0 " +
                           dir + "/x.mp4").c_str(), "r");
      char buf[64] = {0};
      const std::size_t n = std::fread(buf, 1, sizeof buf - 1, probe);
      pclose(probe);
      EXPECT_EQ(std::string(buf, n), "12\n") << "a decodable MP4 of every frame";
    }
    const surf4::Image im = surf4::read_image(exr);
    EXPECT_EQ(im.width, 192);
    EXPECT_EQ(im.height, 192);
    EXPECT_EQ(surf4::read_animation_frames(gif).size(), 12u) << "round " << round;
    EXPECT_EQ(temporaries(dir), std::vector<std::string>{});
  }
}

TEST(OutputSafety, SymlinkedOutputStaysASymlink) {
  const std::string dir = folder("symlink");
  fs::create_directories(dir + "/real");
  ASSERT_EQ(run("render " + kTiny + " -o " + dir + "/real/t.png").status, 0);
  fs::create_symlink("real/t.png", dir + "/link.png");
  ASSERT_EQ(run("render " + kSmall + " -o " + dir + "/link.png").status, 0);
  EXPECT_TRUE(fs::is_symlink(dir + "/link.png"));
  EXPECT_EQ(surf4::read_image(dir + "/real/t.png").width, 64) << "the link's target holds the new image";
  fs::create_symlink("real/p.ply", dir + "/link.ply");
  ASSERT_EQ(run("sample --preset a --depth 8 -o " + dir + "/link.ply").status, 0);
  EXPECT_TRUE(fs::is_symlink(dir + "/link.ply"));
  EXPECT_GT(surf4::read_points(dir + "/real/p.ply").size(), 0u);
  EXPECT_EQ(temporaries(dir), std::vector<std::string>{});
}

TEST(OutputSafety, CollidingNamesAreRefusedBeforeAnyWork) {
  const std::string dir = folder("collide");
  ASSERT_EQ(run("sample --preset a --depth 8 -o " + dir + "/x.ply").status, 0);
  ASSERT_EQ(run("render " + kSmall + " -o " + dir + "/s.png --save-scene " + dir + "/s.toml").status, 0);
  fs::create_hard_link(dir + "/x.ply", dir + "/hard.ply");
  const std::string points = read_all(dir + "/x.ply"), scene = read_all(dir + "/s.toml");
  struct Case {
    std::string args, first, second;
  };
  const std::vector<Case> cases = {
      {"render --points " + dir + "/x.ply --save-scene " + dir + "/x.ply -o " + dir + "/o.png", "--save-scene", "--points"},
      {"render --points " + dir + "/x.ply --save-scene " + dir + "/hard.ply -o " + dir + "/o.png", "--save-scene", "--points"},
      {"render --scene " + dir + "/s.toml --save-scene " + dir + "/sub/../s.toml -o " + dir + "/o.png", "--save-scene", "--scene"},
      {"render " + kSmall + " -o " + dir + "/o.png --save-scene " + dir + "/./o.png", "--save-scene", "-o"},
      {"animate " + kSmall + " --to 0,90,0,0,0,0 --frames 2 -o " + dir + "/o.gif --save-scene " + dir + "/o.gif", "--save-scene",
       "-o"},
      {"profile --preset d --depths 8:8 --refines 0:0 -o " + dir + "/p.png --plot " + dir + "/p.png", "--plot", "-o"},
  };
  fs::create_directories(dir + "/sub");
  for (const Case& c : cases) {
    const CliResult r = run(c.args);
    EXPECT_EQ(r.status, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.first + " '"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(c.second + " '"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("same file"), std::string::npos) << r.err;
  }
  EXPECT_TRUE(read_all(dir + "/x.ply") == points);
  EXPECT_TRUE(read_all(dir + "/s.toml") == scene);
  for (const char* absent : {"o.png", "o.gif", "p.png"}) EXPECT_FALSE(fs::exists(dir + "/" + absent)) << absent;
  // A folder that does not exist is refused before the work too (and is not bad luck at the end).
  const CliResult r = run("render " + kSmall + " -o " + dir + "/no/such/o.png");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("does not exist"), std::string::npos) << r.err;
}

// A folder the user may not write: refused before the work, with the real cause (it was
// reported after the work as "No such file or directory").
TEST(OutputSafety, UnwritableFolderIsRefusedUpFrontWithTheRealCause) {
  if (::geteuid() != 0 || ::access("/usr/bin/setpriv", X_OK) != 0)
    GTEST_SKIP() << "needs root and setpriv to run surf4 as an unprivileged user (root may write anywhere)";
  const std::string dir = folder("unwritable");  // root's, mode 0755: not writable by nobody
  for (const std::string& args : {"profile --preset d --depths 8:8 --refines 0:0 --size 64x64 -o " + dir + "/p.csv",
                                  "sample --preset a --depth 8 -o " + dir + "/x.ply"}) {
    const CliResult r = surf4::test::run_cli(args, "setpriv --reuid=65534 --regid=65534 --clear-groups");
    EXPECT_EQ(r.status, 2) << args << "\n" << r.err;
    EXPECT_NE(r.err.find("Permission denied"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(dir), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("points"), std::string::npos) << "refused before sampling\n" << r.err;
  }
  EXPECT_TRUE(fs::is_empty(dir));
}

TEST(OutputSafety, SceneFileIsWrittenOnlyWhenTheRenderSucceeds) {
  const std::string dir = folder("scene_last");
  {
    std::ofstream f(dir + "/corrupt.ply");
    f << "ply\nformat binary_little_endian 1.0\nelement vertex 100\nproperty float x\nend_header\n\x01\x02";
  }
  const CliResult r = run("render --points " + dir + "/corrupt.ply --size 32x32 --save-scene " + dir + "/s.toml -o " + dir + "/o.png");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_FALSE(fs::exists(dir + "/s.toml")) << "a failed render leaves no scene file";
  EXPECT_FALSE(fs::exists(dir + "/o.png"));
  ASSERT_EQ(run("render " + kSmall + " --save-scene " + dir + "/s.toml -o " + dir + "/o.png").status, 0);
  EXPECT_TRUE(fs::exists(dir + "/s.toml"));
  EXPECT_TRUE(fs::exists(dir + "/o.png"));
}

TEST(OutputSafety, FailedWritesToStdoutExitOne) {
  if (::access("/dev/full", W_OK) != 0) GTEST_SKIP() << "no /dev/full";
  const std::string dir = folder("stdout");
  for (const std::string& args : {"sample --preset a --depth 8 --stats -o " + dir + "/x.ply", std::string("presets"),
                                  std::string("eval --f \"x - y, z\" --at 1,2,3,4 --json")}) {
    const CliResult r = run(args + " > /dev/full");
    EXPECT_EQ(r.status, 1) << args << "\n" << r.err;
    EXPECT_NE(r.err.find("standard output"), std::string::npos) << r.err;
    EXPECT_EQ(run(args + " > /dev/null").status, 0) << args;
  }
}

}  // namespace
