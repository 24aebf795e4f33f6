// The block cache behind PointSet's storage outlives every PointSet: a point set held in static
// storage, made before the cache's first block, is freed at exit after the cache would have been
// destroyed (a test's cache of sampled presets aborted its process with "double free or
// corruption" once every test had passed).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <vector>

#include "core/geom/point_set.h"

namespace surf4 {
namespace {

TEST(BulkAllocator, PointSetsInStaticStorageAreFreedCleanlyAtExit) {
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    static std::vector<PointSet> kept;  // constructed before the cache's first block
    for (int i = 0; i < 3; ++i) {
      kept.emplace_back();
      kept.back().data.resize(std::size_t{3} << 20);  // several 2 MiB blocks through the cache
    }
    kept.erase(kept.begin());  // one freed into the cache now, the others at exit
    std::exit(0);              // runs the static destructors
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "the child died at exit: status " << status;
}

}  // namespace
}  // namespace surf4
