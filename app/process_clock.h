// The program's own stopwatch for --stats: ms_total counts from the process's start (the
// kernel's record of its exec, to its 10 ms clock tick), so that it is the wall time of the
// command: the dynamic loader, argument parsing and setup included (only the exit after the
// --stats line is not).
#pragma once

#include <chrono>

namespace surf4::app {

// When the process started.
std::chrono::steady_clock::time_point process_start();

}  // namespace surf4::app
