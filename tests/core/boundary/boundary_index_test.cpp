// Tests of NearestPointIndex (the Embree wrapper): the nearest segment equals a brute-force
// scan for random segments, points, radii and sets; empty sets; moves; concurrent queries.
#include "core/boundary/nearest_point_index.h"

#include <gtest/gtest.h>
#include <tbb/parallel_for.h>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

namespace surf4 {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

std::vector<Segment3> random_segments(std::size_t count, float max_len, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-2.0f, 2.0f), l(-max_len, max_len);
  std::vector<Segment3> segs(count);
  for (Segment3& s : segs)
    for (int k = 0; k < 3; ++k) {
      s.a[k] = u(rng);
      s.b[k] = s.a[k] + (rng() % 4 == 0 ? 0.0f : l(rng));  // a quarter are points
    }
  return segs;
}

NearestPointIndex::Nearest brute(const std::vector<Segment3>& segs, const float q[3], float d2) {
  NearestPointIndex::Nearest best{d2, std::numeric_limits<uint32_t>::max()};
  for (std::size_t i = 0; i < segs.size(); ++i) {
    const float e = squared_distance(segs[i], q);
    if (e < best.d2) best = {e, static_cast<uint32_t>(i)};
  }
  return best;
}

TEST(SquaredDistance, PointsAndSegments) {
  const Segment3 s{{0, 0, 0}, {2, 0, 0}};
  const float mid[3] = {1, 1, 0}, before[3] = {-1, 0, 1}, after[3] = {4, 0, 0};
  EXPECT_FLOAT_EQ(squared_distance(s, mid), 1.0f);
  EXPECT_FLOAT_EQ(squared_distance(s, before), 2.0f);
  EXPECT_FLOAT_EQ(squared_distance(s, after), 4.0f);
  const Segment3 point{{1, 2, 3}, {1, 2, 3}};
  const float q[3] = {1, 2, 5};
  EXPECT_FLOAT_EQ(squared_distance(point, q), 4.0f);
}

TEST(NearestPointIndex, MatchesBruteForce) {
  std::vector<std::vector<Segment3>> sets = {random_segments(20000, 0.05f, 1), random_segments(300, 0.5f, 2), {},
                                             random_segments(1, 0.1f, 3)};
  const auto copy = sets;
  const NearestPointIndex index(std::move(sets));
  ASSERT_EQ(index.set_count(), 4);
  EXPECT_EQ(index.size(0), 20000u);
  EXPECT_EQ(index.size(2), 0u);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-2.5f, 2.5f), r(0.0f, 1.0f);
  int found = 0, not_found = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    const int set = trial % 4;
    const float q[3] = {u(rng), u(rng), u(rng)};
    // Radii from tiny (mostly no hit) to unbounded.
    const float radius = trial % 5 == 0 ? kInf : std::pow(r(rng), 3.0f);
    const float d2 = radius * radius;
    NearestPointIndex::Nearest got{d2, 12345};
    const bool hit = index.nearest(set, q, got);
    const auto want = brute(copy[static_cast<std::size_t>(set)], q, d2);
    ASSERT_EQ(hit, want.d2 < d2) << "trial " << trial;
    if (hit) {
      ++found;
      ASSERT_EQ(got.d2, want.d2) << "trial " << trial;
      // Ties aside, the same segment.
      ASSERT_EQ(squared_distance(copy[static_cast<std::size_t>(set)][got.index], q), want.d2);
    } else {
      ++not_found;
      ASSERT_EQ(got.d2, d2);
      ASSERT_EQ(got.index, 12345u);
    }
  }
  EXPECT_GT(found, 1000);
  EXPECT_GT(not_found, 500);
}

TEST(NearestPointIndex, EmptyAndMoved) {
  const NearestPointIndex none;
  EXPECT_EQ(none.set_count(), 0);
  NearestPointIndex only_empty(std::vector<std::vector<Segment3>>(3));
  const float q[3] = {0, 0, 0};
  NearestPointIndex::Nearest b{kInf, 0};
  EXPECT_FALSE(only_empty.nearest(1, q, b));

  NearestPointIndex a(std::vector<std::vector<Segment3>>{{Segment3{{1, 0, 0}, {1, 0, 0}}}});
  NearestPointIndex moved(std::move(a));
  EXPECT_EQ(a.set_count(), 0);  // NOLINT: a moved-from index is empty, not broken
  EXPECT_TRUE(moved.nearest(0, q, b));
  EXPECT_FLOAT_EQ(b.d2, 1.0f);
  NearestPointIndex assigned;
  assigned = std::move(moved);
  b = {kInf, 0};
  EXPECT_TRUE(assigned.nearest(0, q, b));
  // Building many indices in a row must not leak (checked under the asan build).
  for (int i = 0; i < 20; ++i) {
    NearestPointIndex tmp(std::vector<std::vector<Segment3>>{random_segments(100, 0.1f, 10 + i)});
    EXPECT_EQ(tmp.size(0), 100u);
  }
}

long resident_kb() {
  long pages = 0, resident = 0;
  if (std::FILE* f = std::fopen("/proc/self/statm", "r")) {
    if (std::fscanf(f, "%ld %ld", &pages, &resident) != 2) resident = 0;
    std::fclose(f);
  }
  return resident * ::sysconf(_SC_PAGESIZE) / 1024;
}

TEST(NearestPointIndex, ReleasesEmbreeMemory) {
  // Embree allocates its BVHs itself, where LeakSanitizer does not see them (a device and
  // scene never released go unreported), so watch the resident size instead: 20 builds of
  // 2 x 20k segments leak ~80 MB if the scenes or the device are not released.
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "AddressSanitizer's quarantine keeps freed memory resident";
#endif
  const auto segs = random_segments(20000, 0.01f, 13);
  long after_warmup = 0;
  for (int i = 0; i < 25; ++i) {
    NearestPointIndex index(std::vector<std::vector<Segment3>>{segs, segs});
    ASSERT_EQ(index.size(1), segs.size());
    if (i == 4) after_warmup = resident_kb();
  }
  EXPECT_LT(resident_kb() - after_warmup, 24 * 1024) << "resident size grew by " << resident_kb() - after_warmup << " kB";
}

TEST(NearestPointIndex, ConcurrentQueriesAgree) {
  auto segs = random_segments(5000, 0.02f, 11);
  const auto copy = segs;
  const NearestPointIndex index(std::vector<std::vector<Segment3>>{std::move(segs)});
  std::vector<float> q(3 * 20000);
  std::mt19937 rng(12);
  std::uniform_real_distribution<float> u(-2.0f, 2.0f);
  for (float& v : q) v = u(rng);
  std::vector<float> got(20000);
  tbb::parallel_for(0, 20000, [&](int i) {
    NearestPointIndex::Nearest b{kInf, 0};
    index.nearest(0, &q[3 * i], b);
    got[i] = b.d2;
  });
  for (int i = 0; i < 20000; i += 37) ASSERT_EQ(got[i], brute(copy, &q[3 * i], kInf).d2);
}

}  // namespace
}  // namespace surf4
