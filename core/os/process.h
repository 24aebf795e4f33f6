// Finding and starting helper programs (ffmpeg for MP4, gnuplot for charts): one way to look
// them up on PATH, to start them with pipes, and to wait for them, so that every caller gets
// the same EINTR handling, close-on-exec pipes and messages.
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

namespace surf4 {

// The folder of the running program (from /proc/self/exe), with its trailing slash; "" when
// it cannot be read.
std::string program_folder();

// The path of the executable regular file `name` in the folders of PATH (an empty entry is the
// current folder), or "" when there is none.
std::string find_program(const std::string& name);

struct SpawnOptions {
  bool pipe_stdout = false;  // also read its standard output through a pipe
  // In a process group of its own, so that a Ctrl-C at the terminal reaches only us and we
  // decide what happens to the child and its half-made output (SignalCleanup kills it).
  bool own_process_group = false;
};

// A started child: its standard input is the write end `stdin_fd` (and with pipe_stdout its
// standard output the read end `stdout_fd`, else -1). The caller closes the descriptors and
// waits for the child (wait_process).
struct ChildProcess {
  pid_t pid = 0;
  int stdin_fd = -1;
  int stdout_fd = -1;
};

// Starts argv[0] (a path, as find_program gives) with `argv`. `name` names the program in
// messages. Throws SystemError ("cannot start <name>: pipe: ..." or "cannot start <name>
// (<path>): ...") when the pipes or the process cannot be made.
ChildProcess spawn_process(const std::vector<std::string>& argv, const std::string& name, const SpawnOptions& options = {});

// Waits for `pid` (through EINTR) and returns its wait status.
int wait_process(pid_t pid);

// How a wait status ended: "exit status N" or "signal N".
std::string wait_status_text(int status);

// Whether a wait status is a normal exit with status 0.
bool exited_cleanly(int status);

}  // namespace surf4
