#include "studio_app/distributed/frame_schedule.h"

#include <gtest/gtest.h>

#include <thread>
#include <vector>

namespace hullcap::distributed {
namespace {

std::vector<int> Sizes(ChunkScheduler& s, int units) {
  std::vector<int> sizes;
  int expect = 0;
  for (auto c = s.Next(); c.first < c.second; c = s.Next()) {
    EXPECT_EQ(c.first, expect);  // consecutive, no gap, no overlap
    expect = c.second;
    sizes.push_back(c.second - c.first);
  }
  EXPECT_EQ(expect, units);
  return sizes;
}

TEST(ChunkSchedulerTest, GuidedChunksShrinkToSingleFrames) {
  for (int units : {1, 5, 37, 600}) {
    for (int workers : {1, 2, 3, 8}) {
      ChunkScheduler s(units, workers, 0, 16);
      const std::vector<int> sizes = Sizes(s, units);
      for (std::size_t i = 0; i < sizes.size(); ++i) {
        EXPECT_GE(sizes[i], 1);
        EXPECT_LE(sizes[i], 16);
        if (i > 0) {
          EXPECT_LE(sizes[i], sizes[i - 1]) << units << " units, " << workers << " workers";
        }
      }
      // The last `workers` chunks hold one frame each, so no worker is left with a long tail.
      for (std::size_t i = sizes.size() > std::size_t(workers) ? sizes.size() - workers : 0; i < sizes.size(); ++i)
        EXPECT_EQ(sizes[i], 1);
      EXPECT_EQ(s.remaining(), 0);
    }
  }
}

TEST(ChunkSchedulerTest, FixedChunksAndEmptyRuns) {
  ChunkScheduler s(10, 3, 4);
  EXPECT_EQ(Sizes(s, 10), (std::vector<int>{4, 4, 2}));
  ChunkScheduler none(0, 3);
  EXPECT_EQ(none.Next().first, none.Next().second);
}

TEST(ChunkSchedulerTest, ConcurrentConsumersGetEveryUnitOnce) {
  const int units = 5000;
  ChunkScheduler s(units, 4, 0, 7);
  std::vector<int> hits(units, 0);
  std::vector<std::thread> threads;
  std::vector<std::vector<std::pair<int, int>>> got(4);
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      for (auto c = s.Next(); c.first < c.second; c = s.Next()) got[t].push_back(c);
    });
  for (auto& th : threads) th.join();
  for (const auto& chunks : got)
    for (const auto& c : chunks)
      for (int i = c.first; i < c.second; ++i) ++hits[i];
  for (int i = 0; i < units; ++i) ASSERT_EQ(hits[i], 1) << "unit " << i;
}

}  // namespace
}  // namespace hullcap::distributed
