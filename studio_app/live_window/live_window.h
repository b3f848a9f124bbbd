// The live window of `hullcap live` (docs/live.md): the hull as a point cloud and the fitted
// skeleton in 3D (orbit and zoom with the mouse, a floor grid), the camera images with their
// silhouettes tinted, and the pipeline's counters. VTK is confined to the .cpp and runs on the
// thread that calls Run() only; the pipeline's track thread merely Offer()s its newest frame into a
// one-item slot (live/latest_slot.h), which the window's ~30 Hz timer picks up.
#pragma once

#include "live/live_result.h"
#include "rigs/rig.h"
#include "studio_app/live_window/camera_mosaic.h"
#include "studio_app/live_window/live_view_frame.h"

#include <functional>
#include <memory>
#include <string>

namespace hullcap::app {

struct LiveWindowOptions {
  int width = 1280, height = 720;  // pixels
  std::string title = "hullcap live";
  double refresh_hz = 30;          // the timer that picks up the newest frame and renders
  // The share of the wall-clock time drawing frames may take (0..1]: after a draw that took d, the
  // next frame is drawn no sooner than d (1/budget - 1) later, so that the window never takes much
  // from the pipeline. With a GPU a draw takes about a millisecond and nothing is held back; with
  // Mesa's software renderer (llvmpipe, Xvfb) a 1280x720 draw takes 30-40 ms of CPU.
  double draw_budget = 0.2;
  // For tests and automation: a PNG of the window once `screenshot_after` frames were processed
  // (and one was shown), with FILE.json beside it describing what it shows; "" = none.
  std::string screenshot;
  int screenshot_after = 10;
  CameraMosaicOptions mosaic;
  std::string Check() const;  // empty when valid, else a sentence naming the field
};

// Colours of the window (RGB 0..1), named so that a screenshot can be checked.
struct LiveWindowColours {
  static constexpr double kBone[3] = {0.15, 0.85, 0.30};    // the skeleton of a frame that fitted
  static constexpr double kFailed[3] = {0.95, 0.12, 0.10};  // the skeleton of a flagged frame
  static constexpr double kJoint[3] = {1.00, 0.80, 0.10};
};

class LiveWindow {
 public:
  enum class End { kSourceDone, kClosed };

  LiveWindow(const CaptureVolume& volume, const LiveWindowOptions& options);  // throws InputError for bad options
  ~LiveWindow();
  LiveWindow(const LiveWindow&) = delete;
  LiveWindow& operator=(const LiveWindow&) = delete;

  // The newest processed frame; from any thread, never waits for the window (a frame the window had
  // no time for is replaced by the next).
  void Offer(LiveViewFrame frame);

  // Opens the window and runs its event loop on this thread until the window is closed or
  // source_done() (asked at every tick: the source ended and its last frames are out) returns true;
  // the newest frame is then drawn whatever the budget. figures() gives the counters (the
  // pipeline's Snapshot()). Throws InputError when no X display is set or the screenshot cannot be
  // written.
  End Run(const std::function<live::LiveResult()>& figures, const std::function<bool()>& source_done);

  long long frames_offered() const;
  long long frames_shown() const;          // frames the window picked up and drew
  std::string screenshot_written() const;  // the PNG written, "" when none (yet)
  // A line for the operator: frames shown and what drawing cost the window's thread.
  std::string Summary() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hullcap::app
