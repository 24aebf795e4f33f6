#include "core/util/memory_budget.h"

#include <sys/resource.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>

namespace surf4 {
namespace {

// MemAvailable in bytes, or 0 when /proc/meminfo does not say.
double mem_available() {
  std::FILE* f = std::fopen("/proc/meminfo", "r");
  if (!f) return 0;
  char line[256];
  double kb = 0;
  while (std::fgets(line, sizeof line, f))
    if (std::sscanf(line, "MemAvailable: %lf kB", &kb) == 1) break;
  std::fclose(f);
  return kb * 1024.0;
}

// The process's current virtual size in bytes (what RLIMIT_AS is measured against).
double virtual_size() {
  std::FILE* f = std::fopen("/proc/self/statm", "r");
  if (!f) return 0;
  double pages = 0;
  if (std::fscanf(f, "%lf", &pages) != 1) pages = 0;
  std::fclose(f);
  return pages * static_cast<double>(sysconf(_SC_PAGE_SIZE));
}

}  // namespace

MemoryBudget memory_budget() {
  MemoryBudget b;
  double avail = mem_available();
  if (avail <= 0) avail = static_cast<double>(sysconf(_SC_PHYS_PAGES)) * static_cast<double>(sysconf(_SC_PAGE_SIZE));
  b.bytes = 0.7 * avail;
  b.source = "the available memory";
  rlimit lim{};
  if (getrlimit(RLIMIT_AS, &lim) == 0 && lim.rlim_cur != RLIM_INFINITY) {
    const double left = static_cast<double>(lim.rlim_cur) - virtual_size();
    const double as = 0.8 * (left > 0 ? left : 0);
    if (as < b.bytes) {
      b.bytes = as;
      b.source = "the address-space limit (ulimit -v)";
    }
  }
  return b;
}

}  // namespace surf4
