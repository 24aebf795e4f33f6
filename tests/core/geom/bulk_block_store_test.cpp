// The block store behind the large arrays (core/geom/bulk_allocator.h): blocks are 2 MB aligned
// and hold what is written to them; freed ones are reused, merged with their free neighbours,
// and cut to size; a request no free range holds alone is gathered from several; bulk_new's
// blocks are told from any other pointer.
#include "core/geom/bulk_allocator.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <atomic>
#include <random>
#include <thread>
#include <utility>
#include <vector>

namespace surf4 {
namespace {

constexpr std::size_t kMB = std::size_t{1} << 20;

bool aligned(const void* p) { return reinterpret_cast<std::uintptr_t>(p) % (2 * kMB) == 0; }

// Fills n bytes with a pattern of `seed` and checks it back.
void fill(void* p, std::size_t n, unsigned seed) {
  auto* b = static_cast<unsigned char*>(p);
  for (std::size_t i = 0; i < n; i += 4096) b[i] = static_cast<unsigned char>(seed + i / 4096);
  b[n - 1] = static_cast<unsigned char>(seed ^ 0x5A);
}
bool holds(const void* p, std::size_t n, unsigned seed) {
  const auto* b = static_cast<const unsigned char*>(p);
  for (std::size_t i = 0; i < n; i += 4096)
    if (b[i] != static_cast<unsigned char>(seed + i / 4096)) return false;
  return b[n - 1] == static_cast<unsigned char>(seed ^ 0x5A);
}

TEST(BulkBlockStore, BlocksAreAlignedHoldTheirBytesAndAreReused) {
  if (!kBulkBlocksReused) GTEST_SKIP() << "under AddressSanitizer every block is its own allocation";
  bulk_block_release_cache();
  std::vector<void*> blocks;
  const std::size_t sizes[] = {2 * kMB, 3 * kMB + 17, 8 * kMB, 5 * kMB};
  for (std::size_t k = 0; k < 4; ++k) {
    blocks.push_back(bulk_block_allocate(sizes[k]));
    ASSERT_NE(blocks.back(), nullptr);
    EXPECT_TRUE(aligned(blocks.back()));
    fill(blocks.back(), sizes[k], static_cast<unsigned>(k));
  }
  for (std::size_t k = 0; k < 4; ++k) EXPECT_TRUE(holds(blocks[k], sizes[k], static_cast<unsigned>(k))) << k;
  // A freed block is handed out again for a request it holds (cut to size: the rest stays free).
  void* big = blocks[2];
  bulk_block_free(big, sizes[2]);
  void* part = bulk_block_allocate(4 * kMB);
  EXPECT_EQ(part, big) << "the freed 8 MB block serves a 4 MB request";
  void* rest = bulk_block_allocate(4 * kMB);
  EXPECT_EQ(static_cast<char*>(rest), static_cast<char*>(big) + 4 * kMB) << "and its other half the next one";
  fill(part, 4 * kMB, 7), fill(rest, 4 * kMB, 8);
  EXPECT_TRUE(holds(part, 4 * kMB, 7) && holds(rest, 4 * kMB, 8));
  // Freed neighbours merge: the two halves make the 8 MB block again.
  bulk_block_free(part, 4 * kMB);
  bulk_block_free(rest, 4 * kMB);
  EXPECT_EQ(bulk_block_allocate(8 * kMB), big);
  bulk_block_free(big, 8 * kMB);
  for (std::size_t k : {0, 1, 3}) bulk_block_free(blocks[k], sizes[k]);
  bulk_block_release_cache();
}

TEST(BulkBlockStore, ARequestNoFreeRangeHoldsIsGatheredFromSeveral) {
  if (!kBulkBlocksReused) GTEST_SKIP() << "under AddressSanitizer every block is its own allocation";
  bulk_block_release_cache();
  // Three 4 MB blocks with a live block between each two: no free range holds 10 MB.
  std::vector<void*> free_later, live;
  for (int k = 0; k < 3; ++k) {
    free_later.push_back(bulk_block_allocate(4 * kMB));
    live.push_back(bulk_block_allocate(2 * kMB));
    fill(live.back(), 2 * kMB, 40u + static_cast<unsigned>(k));
  }
  for (void* p : free_later) bulk_block_free(p, 4 * kMB);
  void* p = bulk_block_allocate(10 * kMB);
  EXPECT_TRUE(aligned(p));
  fill(p, 10 * kMB, 9);
  EXPECT_TRUE(holds(p, 10 * kMB, 9));
  for (int k = 0; k < 3; ++k) EXPECT_TRUE(holds(live[k], 2 * kMB, 40u + static_cast<unsigned>(k))) << "a live block was disturbed";
  bulk_block_free(p, 10 * kMB);
  for (void* q : live) bulk_block_free(q, 2 * kMB);
  bulk_block_release_cache();
}

// Threads allocating, filling, checking and freeing blocks of mixed sizes at once: every block
// keeps its own bytes (no two live blocks share memory), whether cut, gathered or fresh.
TEST(BulkBlockStore, ConcurrentBlocksNeverOverlap) {
  constexpr int kThreads = 4, kRounds = 60;
  std::vector<std::thread> threads;
  std::atomic<int> bad{0};
  for (int t = 0; t < kThreads; ++t)
    threads.emplace_back([t, &bad] {
      std::mt19937 rng(static_cast<unsigned>(t) + 1);
      std::vector<std::pair<void*, std::size_t>> live;
      for (int r = 0; r < kRounds; ++r) {
        if (live.size() < 6 && (live.empty() || rng() % 3 != 0)) {
          const std::size_t bytes = (1 + rng() % 7) * kMB + rng() % 4096;
          void* p = bulk_block_allocate(bytes);
          fill(p, bytes, static_cast<unsigned>(t * 1000 + r));
          live.emplace_back(p, bytes);
          // Remember the seed in the block's own last page, checked when it is freed.
          std::memcpy(static_cast<char*>(p) + bytes - 8, &r, sizeof r);
        } else {
          const std::size_t k = rng() % live.size();
          auto [p, bytes] = live[k];
          int r0 = 0;
          std::memcpy(&r0, static_cast<char*>(p) + bytes - 8, sizeof r0);
          const auto* b = static_cast<const unsigned char*>(p);
          for (std::size_t i = 0; i + 8 < bytes; i += 4096)
            if (b[i] != static_cast<unsigned char>(static_cast<unsigned>(t * 1000 + r0) + i / 4096)) ++bad;
          bulk_block_free(p, bytes);
          live.erase(live.begin() + static_cast<std::ptrdiff_t>(k));
        }
      }
      for (auto [p, bytes] : live) bulk_block_free(p, bytes);
    });
  for (auto& th : threads) th.join();
  EXPECT_EQ(bad.load(), 0) << "a live block's bytes were overwritten";
  bulk_block_release_cache();
}

TEST(BulkBlockStore, BulkDeleteFreesOnlyItsOwnBlocks) {
  void* p = bulk_new(3 * kMB);
  fill(p, 3 * kMB, 3);
  EXPECT_TRUE(holds(p, 3 * kMB, 3));
  void* m = std::aligned_alloc(2 * kMB, 2 * kMB);  // aligned like a block, but malloc's
  ASSERT_NE(m, nullptr);
  EXPECT_FALSE(bulk_delete(m)) << "a pointer the store did not make is not its to free";
  std::free(m);
  EXPECT_FALSE(bulk_delete(nullptr));
  int small = 0;
  EXPECT_FALSE(bulk_delete(&small));
  EXPECT_TRUE(bulk_delete(p));
  EXPECT_FALSE(bulk_delete(p)) << "freed once only";
}

}  // namespace
}  // namespace surf4
