// The live pipeline (live/live_pipeline.h) fed faster than it can process: framesets handed in at
// 1.5 times the rate the real stages reach on the small take (measured first, every frame waited
// for), as cameras do, each built only when it is taken. It must drop whole framesets predictably
// (every frameset processed or dropped, a good part dropped and most not, the processed ones in order), keep
// the latency within what the stages and the queue allow, and hold no more framesets than it admits.
#include "live/live_pipeline.h"

#include "capture/keying/key_stage.h"
#include "carve/carve_stage.h"
#include "icp/track_stage.h"
#include "session/session.h"
#include "tests/live/live_take.h"
#include "tests/support/time_scale.h"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <thread>

namespace hullcap::live {
namespace {
namespace fs = std::filesystem;

// Counts the image buffers allocated through it that are still alive, and the most at once: the
// framesets alive are these over the cameras per frameset (a Mat header sharing a buffer, as the
// keyer's views do, allocates nothing).
class CountingAllocator : public cv::MatAllocator {
 public:
  cv::UMatData* allocate(int dims, const int* sizes, int type, void* data, size_t* step, cv::AccessFlag flags,
                         cv::UMatUsageFlags usage) const override {
    cv::UMatData* u = std_->allocate(dims, sizes, type, data, step, flags, usage);
    if (u) {
      u->currAllocator = u->prevAllocator = this;
      const int now = ++live_;
      for (int peak = peak_; now > peak && !peak_.compare_exchange_weak(peak, now);) {
      }
    }
    return u;
  }
  bool allocate(cv::UMatData* u, cv::AccessFlag flags, cv::UMatUsageFlags usage) const override {
    return std_->allocate(u, flags, usage);
  }
  void deallocate(cv::UMatData* u) const override {
    if (!u) return;
    --live_;
    u->currAllocator = u->prevAllocator = std_;
    std_->deallocate(u);
  }
  int live() const { return live_; }
  int peak() const { return peak_; }

 private:
  cv::MatAllocator* std_ = cv::Mat::getStdAllocator();
  mutable std::atomic<int> live_{0}, peak_{0};
};

// A deep copy of `master` whose images are allocated through `counting`.
Frameset CountedCopy(const Frameset& master, cv::MatAllocator* counting) {
  Frameset out;
  out.frame = master.frame;
  out.cameras.resize(master.cameras.size());
  for (std::size_t c = 0; c < master.cameras.size(); ++c) {
    out.cameras[c].problem = master.cameras[c].problem;
    cv::Mat m;
    m.allocator = counting;
    master.cameras[c].image.copyTo(m);
    out.cameras[c].image = m;
  }
  return out;
}

TEST(LiveOverload, AtOneAndAHalfTimesItsRateItDropsWholeFramesetsWithBoundedLatencyAndMemory) {
  const fs::path dir = fs::temp_directory_path() / ("hullcap_live_overload_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const testing::LiveTake take = testing::MakeLiveTake(dir);
  auto session = std::make_shared<const Session>(Session::Open(take.session_dir));
  SessionCarveOptions co;
  co.carve.voxel_size = 0.01;
  co.carve.mesh = false;
  co.write_ply = false;
  auto key = std::make_shared<const keying::KeyStage>(session, keying::KeySessionOptions{}, nullptr, nullptr,
                                                       StageIo::kMemory);
  auto carve = std::make_shared<const CarveStage>(session, co, StageIo::kMemory);
  auto track = std::make_shared<const TrackStage>(session, take.template_path, TrackOptions{}, StageIo::kMemory);
  std::vector<Frameset> masters;
  for (int i = 0; i < take.frame_count; ++i) masters.push_back(key->ReadFrameset(take.first_frame + i));
  const int cameras = int(masters[0].cameras.size());

  LiveOptions o;  // the defaults: an entrance of 2, 2 frames in flight, drop when full
  o.from_previous = false;  // every fit from the template: the same work whichever frames are dropped

  // The rate the stages reach, every frame waited for (the pipeline kept full).
  double rate = 0;
  {
    LiveOptions w = o;
    w.when_full = WhenFull::kWait;
    LivePipeline pipeline(key, carve, track, w);
    for (int k = 0; k < 8; ++k) pipeline.Push(masters[std::size_t(k) % masters.size()]);
    const LiveResult r = pipeline.Finish();
    ASSERT_EQ(r.frames_processed, 8);
    rate = r.fps;
  }
  ASSERT_GT(rate, 0);

  // 1.5 times that rate, each frameset built (deep-copied, counted) only when the pipeline takes it.
  CountingAllocator counting;
  std::vector<LiveFrame> got;
  int peak_admitted = 0;
  LivePipeline pipeline(key, carve, track, o, [&](const LiveFrame& f) { got.push_back(f); });
  const int n = 45;
  const auto interval = std::chrono::duration_cast<LiveClock::duration>(std::chrono::duration<double>(1 / (1.5 * rate)));
  const auto t0 = LiveClock::now();
  int refused = 0;
  for (int k = 0; k < n; ++k) {
    std::this_thread::sleep_until(t0 + k * interval);
    const Frameset& master = masters[std::size_t(k) % masters.size()];
    refused += !pipeline.Push([&] { return CountedCopy(master, &counting); }, LiveClock::now());
    peak_admitted = std::max(peak_admitted, counting.live());
  }
  const LiveResult r = pipeline.Finish();

  // Predictable drops: each frameset processed or dropped whole, a good part of them dropped and most
  // not. Not exactly a third (1 - 1/1.5): dropping at the entrance leaves a stage idle from the
  // moment a frame leaves until the next frameset arrives, so the overloaded pipeline processes
  // fewer than the waited-for rate (on the idle 2-core machine 6.5 fps against 9.9, about half
  // dropped; under load from other jobs 0.31 to 0.42 dropped).
  EXPECT_EQ(r.frames_in, n);
  EXPECT_EQ(r.frames_dropped, refused);
  EXPECT_EQ(r.frames_in, r.frames_processed + r.frames_dropped);
  const double dropped = double(r.frames_dropped) / n;
  EXPECT_GT(dropped, 0.15) << "the stages ran at " << rate << " fps, then " << r.fps << " fps overloaded";
  EXPECT_LT(dropped, 0.7) << "the stages ran at " << rate << " fps, then " << r.fps << " fps overloaded";
  ASSERT_EQ(int(got.size()), r.frames_processed);
  long long last = -1;
  for (const LiveFrame& f : got) {
    EXPECT_GT(f.sequence, last) << "frames out of order";
    last = f.sequence;
    EXPECT_EQ(f.frame, masters[std::size_t(f.sequence) % masters.size()].frame);
    EXPECT_FALSE(f.flagged) << f.problem;
  }

  // Latency: an admitted frame waits behind at most max_in_flight - 1 frames, each of which takes
  // no longer than its three stages; 50 ms for the threads' hand-offs on a busy machine (scaled in a
  // slower build).
  const double per_frame_max = r.key_ms.max + r.carve_ms.max + r.track_ms.max;
  const double bound = o.max_in_flight * per_frame_max + 50 * hullcap::testing::TimeScale();
  EXPECT_LE(r.latency_ms.p95, bound) << "latency p95 " << r.latency_ms.p95 << " ms, stages at most " << per_frame_max
                                     << " ms a frame";

  // Memory: never more framesets alive than admitted frames (max_in_flight); all released at the end.
  EXPECT_GT(counting.peak(), 0);
  EXPECT_LE(counting.peak(), o.max_in_flight * cameras);
  EXPECT_LE(peak_admitted, o.max_in_flight * cameras);
  EXPECT_EQ(counting.live(), 0);
  std::printf("overload: measured %.1f fps, pushed at %.1f fps: %d in, %d processed, %d dropped (%.2f), "
              "%.1f fps; latency p50 %.0f p95 %.0f max %.0f ms (bound %.0f); at most %.1f framesets alive\n",
              rate, 1.5 * rate, r.frames_in, r.frames_processed, r.frames_dropped, dropped, r.fps, r.latency_ms.p50,
              r.latency_ms.p95, r.latency_ms.max, bound, double(counting.peak()) / cameras);
  if (!std::getenv("HULLCAP_KEEP_TEST_FILES")) fs::remove_all(dir);
}

}  // namespace
}  // namespace hullcap::live
