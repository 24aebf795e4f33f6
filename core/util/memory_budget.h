// How much memory one sampling run may plan to use: most of what the machine has available
// now, and no more than the address-space limit (ulimit -v) leaves, so that a request too big
// for the machine is refused before the work starts instead of ending in std::bad_alloc.
#pragma once

#include <string>

namespace surf4 {

struct MemoryBudget {
  double bytes = 0;
  std::string source;  // what set it, for messages: "the available memory", "ulimit -v"
};

// 70 % of MemAvailable (/proc/meminfo; physical memory where that cannot be read), or 80 %
// of what RLIMIT_AS leaves above the process's current size, whichever is smaller.
MemoryBudget memory_budget();

}  // namespace surf4
