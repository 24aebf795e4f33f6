// AtomicFile: a complete new file or the old one, never a mix; symlinks kept; temporaries
// removed on failure, on discard and by a signal in a process without a SignalCleanup.
#include "core/os/atomic_file.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <memory>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/os/signal_cleanup.h"

namespace surf4 {
namespace {

namespace fs = std::filesystem;

class AtomicFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = (fs::temp_directory_path() / ("surf4_atomic_file_" + std::to_string(::getpid()))).string();
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return dir_ + "/" + name; }
  std::vector<std::string> list() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_)) names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
  }
  std::string dir_;
};

std::string read_all(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void write_plain(const std::string& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

TEST_F(AtomicFileTest, CommitReplacesAndKeepsTheModeDiscardKeepsTheOldFile) {
  write_plain(path("a.txt"), "old");
  ::chmod(path("a.txt").c_str(), 0640);
  {
    AtomicFile f(path("a.txt"));
    f.write("new contents");
    EXPECT_EQ(read_all(path("a.txt")), "old") << "the target changes only on commit";
    EXPECT_EQ(list().size(), 2u) << "a temporary beside the target";
    f.commit();
  }
  EXPECT_EQ(read_all(path("a.txt")), "new contents");
  struct stat st {};
  ASSERT_EQ(::stat(path("a.txt").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0640u);
  {
    AtomicFile f(path("a.txt"));
    f.write("abandoned");
  }  // destroyed without commit
  {
    AtomicFile f(path("a.txt"));
    f.write("discarded");
    f.discard();
    EXPECT_THROW(f.write("more"), OutputFileError);
  }
  EXPECT_EQ(read_all(path("a.txt")), "new contents");
  EXPECT_EQ(list(), std::vector<std::string>{"a.txt"});
}

TEST_F(AtomicFileTest, TemporariesAreUniqueSoConcurrentWritersNeverMix) {
  AtomicFile a(path("x.bin")), b(path("x.bin"));
  EXPECT_NE(a.temp_path(), b.temp_path());
  a.write(std::string(100000, 'a'));
  b.write(std::string(50000, 'b'));
  a.commit();
  b.commit();
  EXPECT_EQ(read_all(path("x.bin")), std::string(50000, 'b'));
  EXPECT_EQ(list(), std::vector<std::string>{"x.bin"});
}

TEST_F(AtomicFileTest, WritesThroughASymlinkWhichStays) {
  fs::create_directories(path("real"));
  write_plain(path("real/t.txt"), "old");
  fs::create_symlink("real/t.txt", path("link.txt"));
  fs::create_symlink("real/absent.txt", path("dangling.txt"));
  write_file_atomically(path("link.txt"), "through the link");
  write_file_atomically(path("dangling.txt"), "created");
  EXPECT_TRUE(fs::is_symlink(path("link.txt")));
  EXPECT_TRUE(fs::is_symlink(path("dangling.txt")));
  EXPECT_EQ(read_all(path("real/t.txt")), "through the link");
  EXPECT_EQ(read_all(path("real/absent.txt")), "created");
  std::vector<std::string> in_real;
  for (const auto& e : fs::directory_iterator(path("real"))) in_real.push_back(e.path().filename().string());
  EXPECT_EQ(in_real.size(), 2u) << "no temporary left beside the target";
}

TEST_F(AtomicFileTest, FailuresNameTheFileAndTheCauseAndLeaveNothing) {
  auto message = [](const std::string& p) {
    try {
      write_file_atomically(p, "x");
    } catch (const OutputFileError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  std::string m = message(path("no/such/dir/f.txt"));
  EXPECT_NE(m.find(path("no/such/dir/f.txt")), std::string::npos) << m;
  EXPECT_NE(m.find("No such file or directory"), std::string::npos) << m;
  fs::create_directories(path("d"));
  EXPECT_NE(message(path("d")).find("directory"), std::string::npos);
  ASSERT_EQ(::mkfifo(path("fifo").c_str(), 0600), 0);
  EXPECT_NE(message(path("fifo")).find("not a regular file"), std::string::npos);
  EXPECT_TRUE(fs::is_fifo(path("fifo"))) << "a FIFO is never replaced by a plain file";
  // A symlink to a device is followed, and the device is not replaced either.
  fs::create_symlink("/dev/null", path("null"));
  EXPECT_NE(message(path("null")).find("not a regular file"), std::string::npos);
  EXPECT_TRUE(fs::is_character_file("/dev/null"));
  EXPECT_EQ(list(), (std::vector<std::string>{"d", "fifo", "null"}));
}

TEST_F(AtomicFileTest, CommitAllRenamesEveryFile) {
  write_plain(path("a"), "old a");
  std::vector<std::unique_ptr<AtomicFile>> files;
  for (const char* n : {"a", "b", "c"}) {
    files.push_back(std::make_unique<AtomicFile>(path(n)));
    files.back()->write(std::string("new ") + n);
    files.back()->close();  // closed files hold no descriptor and still commit
  }
  EXPECT_EQ(read_all(path("a")), "old a");
  commit_all({files[0].get(), files[1].get(), files[2].get()});
  EXPECT_EQ(read_all(path("a")), "new a");
  EXPECT_EQ(read_all(path("c")), "new c");
  EXPECT_EQ(list(), (std::vector<std::string>{"a", "b", "c"}));
}

// A child writes a temporary and is ended by a signal with its default action: the writer's
// own handler removes the temporary, and the process still dies of that signal.
int die_while_writing(const std::string& target, int sig, bool with_cleanup) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::unique_ptr<SignalCleanup> cleanup;
    if (with_cleanup) cleanup = std::make_unique<SignalCleanup>(4, 256);
    AtomicFile f(target);
    f.write("partial");
    ::raise(sig);
    ::_exit(0);  // not reached
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  return status;
}

TEST_F(AtomicFileTest, SignalsRemoveTheTemporaryWithOrWithoutSignalCleanup) {
  write_plain(path("keep.txt"), "old");
  for (int sig : {SIGTERM, SIGINT, SIGHUP})
    for (bool with_cleanup : {false, true}) {
      const int status = die_while_writing(path("keep.txt"), sig, with_cleanup);
      EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == sig) << "signal " << sig << ", status " << status;
      EXPECT_EQ(list(), std::vector<std::string>{"keep.txt"}) << "signal " << sig << (with_cleanup ? " with" : " without")
                                                               << " SignalCleanup";
      EXPECT_EQ(read_all(path("keep.txt")), "old");
    }
}

TEST_F(AtomicFileTest, AnIgnoredSignalStaysIgnored) {
  struct sigaction ign {}, old {};
  ign.sa_handler = SIG_IGN;
  sigemptyset(&ign.sa_mask);
  ASSERT_EQ(::sigaction(SIGHUP, &ign, &old), 0);
  {
    AtomicFile f(path("x"));
    struct sigaction now {};
    ::sigaction(SIGHUP, nullptr, &now);
    EXPECT_EQ(now.sa_handler, SIG_IGN) << "nohup must keep working";
  }
  ::sigaction(SIGHUP, &old, nullptr);
}

}  // namespace
}  // namespace surf4
