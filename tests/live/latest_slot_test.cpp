// The hand-off from the live pipeline's track thread to the live window (live/latest_slot.h): the
// newest item wins, taking empties the slot, and a producer never waits for a slow consumer.
#include "live/latest_slot.h"

#include <gtest/gtest.h>

#include <atomic>
#include <memory>
#include <thread>
#include <vector>

namespace hullcap::live {
namespace {

TEST(LatestSlotTest, TheNewestItemWinsAndTakingEmptiesTheSlot) {
  LatestSlot<int> slot;
  EXPECT_FALSE(slot.Take().has_value());
  slot.Put(1);
  slot.Put(2);
  slot.Put(3);
  const std::optional<int> got = slot.Take();
  ASSERT_TRUE(got.has_value());
  EXPECT_EQ(*got, 3);
  EXPECT_FALSE(slot.Take().has_value());  // nothing new since
  EXPECT_EQ(slot.puts(), 3);
  EXPECT_EQ(slot.overwritten(), 2);
  slot.Put(4);
  EXPECT_EQ(slot.Take().value_or(-1), 4);
  EXPECT_EQ(slot.overwritten(), 2);
}

TEST(LatestSlotTest, TakesMoveOnlyItems) {
  LatestSlot<std::unique_ptr<int>> slot;
  slot.Put(std::make_unique<int>(7));
  std::optional<std::unique_ptr<int>> got = slot.Take();
  ASSERT_TRUE(got && *got);
  EXPECT_EQ(**got, 7);
}

// A consumer that holds what it took as long as it likes does not hold up the producer: every Put
// completes while the consumer keeps an item, and what the consumer sees only goes forward.
TEST(LatestSlotTest, TheProducerNeverWaitsForTheConsumer) {
  LatestSlot<std::shared_ptr<const int>> slot;
  std::atomic<bool> consumer_holding{false}, release{false};
  std::thread consumer([&] {
    std::optional<std::shared_ptr<const int>> held;
    while (!(held = slot.Take())) std::this_thread::yield();
    consumer_holding = true;
    while (!release) std::this_thread::yield();  // "rendering": the item is in use, outside the slot
  });
  slot.Put(std::make_shared<const int>(0));
  while (!consumer_holding) std::this_thread::yield();
  for (int i = 1; i <= 10000; ++i) slot.Put(std::make_shared<const int>(i));  // all done while it holds one
  EXPECT_EQ(slot.puts(), 10001);
  release = true;
  consumer.join();
  const auto last = slot.Take();
  ASSERT_TRUE(last.has_value());
  EXPECT_EQ(**last, 10000);
  EXPECT_EQ(slot.overwritten(), 9999);
}

TEST(LatestSlotTest, AConsumerSeesOnlyNewerItems) {
  LatestSlot<int> slot;
  constexpr int kItems = 20000;
  std::thread producer([&] {
    for (int i = 1; i <= kItems; ++i) slot.Put(i);
  });
  std::vector<int> seen;
  while (seen.empty() || seen.back() < kItems) {
    if (std::optional<int> v = slot.Take()) seen.push_back(*v);
  }
  producer.join();
  for (std::size_t k = 1; k < seen.size(); ++k) ASSERT_LT(seen[k - 1], seen[k]) << "at " << k;
  EXPECT_EQ(seen.back(), kItems);
  EXPECT_EQ(slot.puts(), kItems);
  EXPECT_EQ(slot.overwritten() + long(seen.size()), kItems);
}

}  // namespace
}  // namespace hullcap::live
