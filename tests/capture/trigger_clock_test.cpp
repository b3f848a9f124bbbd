#include "capture/trigger_clock.h"

#include <gtest/gtest.h>

#include <thread>
#include <vector>

namespace hullcap::capture {
namespace {

TEST(TriggerClock, GridMapsFramesToTheNearestTrigger) {
  TriggerClock clock;
  clock.ResetGrid(1e9 / 30.0);
  EXPECT_EQ(clock.SeqFor(123), -1);  // no epoch yet
  const std::uint64_t epoch = 1'000'000'000'000;
  EXPECT_EQ(clock.SetEpochOnce(epoch), epoch);
  EXPECT_EQ(clock.SetEpochOnce(epoch + 5), epoch);  // the first caller wins
  for (std::int64_t k = 0; k < 1000; ++k) {
    const std::uint64_t t = clock.TimeOf(k);
    EXPECT_EQ(clock.SeqFor(t), k);
    EXPECT_EQ(clock.SeqFor(t + 3'000'000), k);   // cameras stamp a few ms after the trigger
    EXPECT_EQ(clock.SeqFor(t - 3'000'000 + (k == 0 ? 3'000'000 : 0)), k);
  }
  EXPECT_EQ(clock.SeqFor(epoch - 30'000'000), -1);
}

TEST(TriggerClock, IssuedTriggersOwnTheFramesThatFollowThem) {
  TriggerClock clock;
  clock.ResetIssued(8);
  EXPECT_EQ(clock.SeqFor(50), -1);
  const std::uint64_t times[] = {100, 250, 260, 400, 1000};
  for (std::uint64_t t : times) clock.RecordTrigger(t);
  EXPECT_EQ(clock.triggers_issued(), 5);
  EXPECT_EQ(clock.SeqFor(99), -1);
  EXPECT_EQ(clock.SeqFor(100), 0);
  EXPECT_EQ(clock.SeqFor(249), 0);
  EXPECT_EQ(clock.SeqFor(255), 1);
  EXPECT_EQ(clock.SeqFor(260), 2);
  EXPECT_EQ(clock.SeqFor(999), 3);
  EXPECT_EQ(clock.SeqFor(5000), 4);
  EXPECT_EQ(clock.TimeOf(3), 400u);
  // The history is bounded; old triggers are forgotten, numbering continues.
  for (int i = 0; i < 20; ++i) clock.RecordTrigger(2000 + 10 * std::uint64_t(i));
  EXPECT_EQ(clock.triggers_issued(), 25);
  EXPECT_EQ(clock.SeqFor(2125), 17);  // the 8 remembered: triggers 17..24
  EXPECT_EQ(clock.SeqFor(2195), 24);
  EXPECT_EQ(clock.SeqFor(2005), -1);  // older than the history: unknown
  EXPECT_EQ(clock.TimeOf(1), 0u);
}

TEST(TriggerClock, RecordsFromOneThreadWhileAnotherAsks) {
  TriggerClock clock;
  clock.ResetIssued(100000);
  std::thread writer([&] {
    for (int i = 0; i < 20000; ++i) clock.RecordTrigger(std::uint64_t(i) * 10);
  });
  std::int64_t last = -1;
  bool monotonic = true;
  for (int i = 0; i < 20000; ++i) {
    const std::int64_t s = clock.SeqFor(std::uint64_t(i) * 10 + 5);
    if (s < last) monotonic = false;
    last = s;
  }
  writer.join();
  EXPECT_TRUE(monotonic);
  EXPECT_EQ(clock.SeqFor(199995), 19999);
}

// A frame filled late in its period (a fake camera's thread woken late) keeps the period's start,
// so frames of one instant share a timestamp however late each thread ran.
TEST(FramePeriodStart, ALateFillKeepsThePeriodItWasDueIn) {
  const std::uint32_t period_us = 33333;  // 30 fps, as the fake camera's register holds it
  const std::uint64_t k = 53'000'000'000ULL;  // a period index of today (about 5.3e10 periods since 1970)
  const std::uint64_t start_ns = k * period_us * 1000;
  EXPECT_EQ(FramePeriodStart(start_ns, period_us), start_ns);
  EXPECT_EQ(FramePeriodStart(start_ns + 40'000, period_us), start_ns);            // woken 40 us late
  EXPECT_EQ(FramePeriodStart(start_ns + 25'000'000, period_us), start_ns);        // 25 ms late
  EXPECT_EQ(FramePeriodStart(start_ns + 33'332'999, period_us), start_ns);        // the last ns of it
  EXPECT_EQ(FramePeriodStart(start_ns + 33'333'000, period_us), start_ns + 33'333'000);  // the next period
  EXPECT_EQ(FramePeriodStart(start_ns + 70'000'000, period_us), start_ns + 66'666'000);  // two periods on
  EXPECT_EQ(FramePeriodStart(start_ns + 123, 0), start_ns + 123);                 // no period: unchanged
}

}  // namespace
}  // namespace hullcap::capture
