#include "capture/rig_cameras.h"

#include "common/input_error.h"
#include "rigs/rig_io.h"

namespace hullcap::capture {

std::string RigCamerasOptions::Check() const {
  if (rig.cameras.empty()) return "the rig has no cameras";
  if (!(discovery_timeout_s >= 0)) return "discovery_timeout_s must not be negative";
  if (!(camera_lost_timeout_s > 0)) return "camera_lost_timeout_s must be positive";
  std::string p = profile.Check();
  if (!p.empty()) return "profile: " + p;
  p = profile.CheckAgainstRig(rig);
  if (!p.empty()) return p;
  if (simulated) {
    p = simulation.Check();
    if (!p.empty()) return p;
  }
  return "";
}

namespace {
// Runs before any member is built: nothing is raised or opened for options that are wrong.
StreamPriority CheckedPriority(const RigCamerasOptions& o) {
  if (const std::string problem = o.Check(); !problem.empty()) throw InputError("cameras: " + problem);
  ValidateRig(o.rig, "rig '" + o.rig.name + "'");
  return o.priority;
}

CameraArrayOptions ArrayOptions(const RigCamerasOptions& o) {
  CameraArrayOptions ao;
  ao.cameras = CameraSpecsFromRig(o.rig);
  ao.profile = o.profile;
  ao.simulated = o.simulated;
  ao.simulation = o.simulation;
  ao.discovery_timeout_s = o.discovery_timeout_s;
  ao.camera_lost_timeout_s = o.camera_lost_timeout_s;
  ao.on_camera_lost = [after = o.after_loss, notice = o.notice, then = o.on_camera_lost](const CameraLoss& l) {
    CameraLoss told = l;
    told.continues = after;
    if (notice) notice(told.Sentence());
    if (then) then(told);
  };
  return ao;
}
}  // namespace

RigCameras::RigCameras(const RigCamerasOptions& options)
    : after_loss_(options.after_loss), priority_(CheckedPriority(options)), array_(ArrayOptions(options)) {}

CaptureStats RigCameras::Stats() const {
  CaptureStats s = array_.Stats();
  for (CameraLoss& l : s.lost) l.continues = after_loss_;
  return s;
}

}  // namespace hullcap::capture
