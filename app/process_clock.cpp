// process_start(): read once during static initialisation.
#include "app/process_clock.h"

namespace surf4::app {
namespace {

const std::chrono::steady_clock::time_point g_start = std::chrono::steady_clock::now();

}  // namespace

std::chrono::steady_clock::time_point process_start() { return g_start; }

}  // namespace surf4::app
