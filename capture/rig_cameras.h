// A rig's cameras opened for a take, the one way every command that films opens them (`hullcap
// record` through Record(), `hullcap live --rig`): the rig and the capture profile checked against
// each other, the stream threads' priority raised before any of them exists, every camera found by
// serial and configured (capture/camera_array.h), and a camera lost mid-take told to the operator as
// a sentence that says what the take does next.
#pragma once

#include "capture/camera_array.h"
#include "capture/capture_profile.h"
#include "capture/capture_stats.h"
#include "capture/frame_source.h"
#include "capture/thread_priority.h"
#include "rigs/rig.h"

#include <functional>
#include <string>

namespace hullcap::capture {

struct RigCamerasOptions {
  Rig rig;                  // cameras (names, serials, image sizes), in rig order
  CaptureProfile profile;
  bool simulated = false;   // the in-process simulated studio (fed by `simulation`) instead of the rig's cameras
  SimulatedStudioOptions simulation;
  // Of this thread while the cameras are open, and so of every capture thread created meanwhile.
  StreamPriority priority = StreamPriority::kRealtime;
  double discovery_timeout_s = 5.0;    // seconds to wait for cameras that have not answered yet
  double camera_lost_timeout_s = 1.0;  // seconds of silence after which a camera is lost (CameraArrayOptions)
  // What the take does once a camera is lost; ends the sentence the operator is told, e.g. "the
  // recording continues without it, its frames flagged missing".
  std::string after_loss;
  std::function<void(const std::string&)> notice;         // that sentence, on the collector thread
  std::function<void(const CameraLoss&)> on_camera_lost;  // after the notice (keep it short)
  std::string Check() const;  // empty when valid, else a sentence naming the field
};

class RigCameras {
 public:
  // Checks the options and the rig, raises the priority and opens the cameras. Throws InputError
  // naming each camera not found (name and serial) and each feature a camera refuses.
  explicit RigCameras(const RigCamerasOptions& options);
  RigCameras(const RigCameras&) = delete;
  RigCameras& operator=(const RigCameras&) = delete;

  CameraArray& array() { return array_; }
  const CameraArray& array() const { return array_; }
  // Empty when the asked-for priority was obtained, else a sentence saying what was used instead.
  const std::string& priority_note() const { return priority_.note(); }
  // The cameras' statistics, each loss carrying what the take did after it.
  CaptureStats Stats() const;

 private:
  std::string after_loss_;
  ScopedThreadPriority priority_;  // before the array: its threads inherit the priority
  CameraArray array_;
};

}  // namespace hullcap::capture
