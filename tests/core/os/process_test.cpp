// find_program and spawn_process: a program found on PATH runs with our pipe as its standard
// input (and output), and its wait status reads back.
#include "core/os/process.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <string>

namespace surf4 {
namespace {

TEST(Process, FindsAProgramOnPathAndNotAMissingOne) {
  const std::string sh = find_program("sh");
  ASSERT_FALSE(sh.empty());
  EXPECT_EQ(access(sh.c_str(), X_OK), 0);
  EXPECT_EQ(find_program("surf4-no-such-program"), "");
}

TEST(Process, PipesStdinToStdoutAndReportsTheExitStatus) {
  const std::string sh = find_program("sh");
  ASSERT_FALSE(sh.empty());
  SpawnOptions o;
  o.pipe_stdout = true;
  // Echoes its input back, then exits with 3: both directions and the status in one child.
  const ChildProcess c = spawn_process({sh, "-c", "cat; exit 3"}, "sh", o);
  const std::string text = "through the pipe\n";
  ASSERT_EQ(::write(c.stdin_fd, text.data(), text.size()), static_cast<ssize_t>(text.size()));
  ::close(c.stdin_fd);
  std::string got;
  char buf[256];
  for (ssize_t n; (n = ::read(c.stdout_fd, buf, sizeof buf)) > 0;) got.append(buf, static_cast<std::size_t>(n));
  ::close(c.stdout_fd);
  const int status = wait_process(c.pid);
  EXPECT_EQ(got, text);
  EXPECT_FALSE(exited_cleanly(status));
  EXPECT_EQ(wait_status_text(status), "exit status 3");
}

TEST(Process, ACleanExitIsClean) {
  const std::string sh = find_program("sh");
  ASSERT_FALSE(sh.empty());
  const ChildProcess c = spawn_process({sh, "-c", "exit 0"}, "sh");
  EXPECT_EQ(c.stdout_fd, -1);
  ::close(c.stdin_fd);
  EXPECT_TRUE(exited_cleanly(wait_process(c.pid)));
}

TEST(Process, ASignalIsNamed) {
  const std::string sh = find_program("sh");
  ASSERT_FALSE(sh.empty());
  const ChildProcess c = spawn_process({sh, "-c", "kill -9 $$"}, "sh");
  ::close(c.stdin_fd);
  EXPECT_EQ(wait_status_text(wait_process(c.pid)), "signal 9");
}

}  // namespace
}  // namespace surf4
