// The program's own stopwatch for --stats: ms_total counts from the program's start (its
// static initialisation, right after the dynamic loader has mapped its libraries), so that
// it is the wall time of the command, argument parsing and setup included.
#pragma once

#include <chrono>

namespace surf4::app {

// When the program started.
std::chrono::steady_clock::time_point process_start();

}  // namespace surf4::app
