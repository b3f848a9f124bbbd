// The live studio's pipeline: framesets handed in from a source thread (cameras, a played take) go
// through the key, carve and track stages in memory (session/frame_stage.h, built by the caller with
// StageIo::kMemory), nothing written. Each stage is one thread that works on one frame at a time
// (keying runs its cameras in parallel inside), and frames overlap across the stages: while frame
// n is tracked, n+1 is carved and n+2 keyed. When the pipeline falls behind, whole framesets are
// dropped at the entrance (LiveOptions: a bounded queue, and a bound on the frames in flight) and
// counted, so latency stays bounded and no frame is left half-processed. docs/live.md.
#pragma once

#include "capture/keying/key_stage.h"
#include "carve/carve_stage.h"
#include "icp/track_stage.h"
#include "live/live_options.h"
#include "live/live_result.h"
#include "session/frameset.h"
#include "session/silhouette_set.h"

#include <chrono>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace hullcap::live {

using LiveClock = std::chrono::steady_clock;

// One finished frame, as the per-frame callback sees it.
struct LiveFrame {
  long long sequence = 0;          // order of the Push() that brought it (a looped take repeats frames)
  int frame = 0;                   // the frameset's frame number
  LiveClock::time_point captured;  // as given to Push()
  SilhouetteSet silhouettes;       // per rig camera
  // The camera images keyed (LiveOptions::keep_images; otherwise null: they are released once keyed).
  // Shared, not copied: a window keeps the newest frame's images without costing the pipeline.
  std::shared_ptr<const Frameset> images;
  FrameCarveRecord hull;           // the hull (occupancy and surface; the mesh when the carver makes one)
  TrackedFrame pose;               // the fit; not ok = flagged
  bool flagged = false;
  std::string problem;             // why a stage gave no result ("" when every stage ran)
  double key_ms = 0, carve_ms = 0, track_ms = 0;
  double latency_ms = 0;           // captured -> pose ready
};
// Runs on the track stage's thread for every processed frame, in order; keep it short (it holds up
// the next frame's fit). An exception it throws is reported by Finish().
using LiveFrameCallback = std::function<void(const LiveFrame&)>;

class LivePipeline {
 public:
  // Starts the stage threads. Throws InputError for bad options or a missing stage.
  LivePipeline(std::shared_ptr<const keying::KeyStage> key, std::shared_ptr<const CarveStage> carve,
               std::shared_ptr<const TrackStage> track, const LiveOptions& options,
               LiveFrameCallback on_frame = nullptr);
  ~LivePipeline();  // finishes (waits for the frames in flight)
  LivePipeline(const LivePipeline&) = delete;
  LivePipeline& operator=(const LivePipeline&) = delete;

  // Hands a frameset in (from one source thread). Returns false when it was dropped because the
  // entrance was full or max_in_flight frames were in flight (WhenFull::kDrop); with WhenFull::kWait
  // it waits for room. After Finish() it throws std::logic_error.
  bool Push(Frameset frameset, LiveClock::time_point captured = LiveClock::now());
  // The same, building the frameset (e.g. converting the cameras' buffers) only when it will be
  // taken: a dropped frameset then costs nothing. A throw from `make` counts it as dropped.
  bool Push(const std::function<Frameset()>& make, LiveClock::time_point captured = LiveClock::now());
  // Takes no more framesets, processes those in flight, stops the threads and returns the figures.
  // Throws std::runtime_error when the per-frame callback threw. Idempotent.
  LiveResult Finish();
  // The figures so far (thread-safe; for progress lines).
  LiveResult Snapshot() const;

 private:
  struct Work;
  struct Queues;
  void KeyLoop();
  void CarveLoop();
  void TrackLoop();
  LiveResult Figures(LiveClock::time_point end) const;

  std::shared_ptr<const keying::KeyStage> key_;
  std::shared_ptr<const CarveStage> carve_;
  std::shared_ptr<const TrackStage> track_;
  LiveOptions options_;
  LiveFrameCallback on_frame_;
  std::unique_ptr<Queues> queues_;
  std::vector<std::thread> threads_;

  mutable std::mutex mu_;  // guards what follows
  bool finished_ = false;  // Finish() was called
  bool done_ = false;      // and final_ holds the figures
  long long pushed_ = 0;
  int dropped_ = 0, processed_ = 0, flagged_ = 0;
  int in_flight_ = 0;                // admitted, pose not yet ready
  std::condition_variable room_;     // in_flight_ went down (WhenFull::kWait)
  bool started_ = false;
  LiveClock::time_point start_, end_;
  std::vector<double> latency_ms_, key_ms_, carve_ms_, track_ms_;
  int cameras_ = 0, width_ = 0, height_ = 0;
  std::string callback_error_;
  LiveResult final_;
};

}  // namespace hullcap::live
