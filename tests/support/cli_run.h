// Running the `surf4` program from a test: its exit status, stdout and stderr, and fresh
// scratch folders. Shared by the command tests of every folder under tests/.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#ifndef SURF4_BINARY
#error "SURF4_BINARY (the path of the surf4 program) must be defined by the build"
#endif

namespace surf4::test {

struct CliResult {
  int status = -1;  // the exit status; -1 when the program did not exit normally
  std::string out, err;
};

// `env surf4 args` through the shell (env: assignments such as "SURF4_X=1", may be empty).
// stderr goes through a file named after this process and call, so tests that ctest runs
// side by side do not read each other's messages.
inline CliResult run_cli(const std::string& args, const std::string& env = "") {
  static std::atomic<int> calls{0};
  const std::filesystem::path err_path = std::filesystem::temp_directory_path() /
                                         ("surf4_test_stderr_" + std::to_string(::getpid()) + "_" + std::to_string(calls++) + ".txt");
  const std::string cmd = env + " " + std::string(SURF4_BINARY) + " " + args + " 2>" + err_path.string();
  CliResult r;
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  if (FILE* e = std::fopen(err_path.c_str(), "r")) {
    while ((n = std::fread(buf, 1, sizeof buf, e)) > 0) r.err.append(buf, n);
    std::fclose(e);
  }
  std::error_code ec;
  std::filesystem::remove(err_path, ec);
  return r;
}

// The folders fresh_folder made, removed when the test program ends (unless SURF4_KEEP_TEST_FILES
// is set, to look at them), so that test runs leave nothing in the temporary directory.
class ScratchFolders {
 public:
  static ScratchFolders& get() {
    static ScratchFolders folders;
    return folders;
  }
  void add(const std::filesystem::path& p) { paths_.push_back(p); }
  ScratchFolders(const ScratchFolders&) = delete;
  ScratchFolders& operator=(const ScratchFolders&) = delete;
  ~ScratchFolders() {
    if (std::getenv("SURF4_KEEP_TEST_FILES")) return;
    std::error_code ec;
    for (const auto& p : paths_) std::filesystem::remove_all(p, ec);
  }

 private:
  ScratchFolders() = default;
  std::vector<std::filesystem::path> paths_;
};

// An empty folder `surf4_<prefix>_<name>_<pid>` in the temporary directory (emptied if it
// exists), removed at exit. The process id keeps two test runs at once (two build trees) out of
// each other's way.
inline std::string fresh_folder(const std::string& prefix, const std::string& name) {
  const std::filesystem::path p = std::filesystem::temp_directory_path() /
                                  ("surf4_" + prefix + "_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  ScratchFolders::get().add(p);
  return p.string();
}

// surf4 `args` started directly (no shell), stderr to /dev/null, with SIGINT and SIGTERM at
// their default actions as a terminal would leave them, whatever the test runner did with its
// own. Returns the child's pid (0 when it could not be started).
inline pid_t start_cli(const std::vector<std::string>& args) {
  std::vector<std::string> all = {SURF4_BINARY};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, STDERR_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  sigset_t dfl;
  sigemptyset(&dfl);
  sigaddset(&dfl, SIGINT);
  sigaddset(&dfl, SIGTERM);
  posix_spawnattr_setsigdefault(&attr, &dfl);
  sigset_t none;
  sigemptyset(&none);
  posix_spawnattr_setsigmask(&attr, &none);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGDEF | POSIX_SPAWN_SETSIGMASK);
  pid_t pid = 0;
  if (posix_spawn(&pid, SURF4_BINARY, &fa, &attr, argv.data(), environ) != 0) pid = 0;
  posix_spawn_file_actions_destroy(&fa);
  posix_spawnattr_destroy(&attr);
  return pid;
}

}  // namespace surf4::test
