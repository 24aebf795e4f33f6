// The block cache behind PointSet's storage outlives every PointSet: a point set held in static
// storage, made before the cache's first block, is freed at exit after the cache would have been
// destroyed (a test's cache of sampled presets aborted its process with "double free or
// corruption" once every test had passed).
#include <gtest/gtest.h>
#include <cstdlib>
#include <vector>

#include "core/geom/point_set.h"

namespace surf4 {
namespace {

// A fresh process (gtest's "threadsafe" death-test style re-runs this binary for the child):
// a fork of the already threaded test process, exiting through the sanitizers' leak check,
// hung in LeakSanitizer's stop-the-world under the asan preset.
TEST(BulkAllocatorDeathTest, PointSetsInStaticStorageAreFreedCleanlyAtExit) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(
      {
        static std::vector<PointSet> kept;  // constructed before the cache's first block
        for (int i = 0; i < 3; ++i) {
          kept.emplace_back();
          kept.back().data.resize(std::size_t{3} << 20);  // several 2 MiB blocks through the cache
        }
        kept.erase(kept.begin());  // one freed into the cache now, the others at exit
        std::exit(0);              // runs the static destructors
      },
      ::testing::ExitedWithCode(0), "")
      << "the child died at exit";
}

}  // namespace
}  // namespace surf4
