// Tracking files (docs/formats.md, "Tracking"): one pose file per frame, "hullcap-pose/1"
// (<session>/tracking/<frame, 6 digits>.json, written by whichever process solved the frame), and the
// session's summary "hullcap-tracking/1" (tracking.json) with joints.csv and angles.csv beside it.
#pragma once

#include "icp/hierarchical_icp.h"
#include "skeleton/body_template.h"
#include "skeleton/kinematic_model.h"

#include <string>
#include <vector>

namespace hullcap {

// One tracked frame: the fit and where its hull came from.
struct TrackedFrame {
  int frame = 0;
  std::string hull;  // hull file used, relative to the session folder ("" when none was found)
  FrameFit fit;      // status, reason, pose, placements and figures (seconds is not stored)
};

// The pose file of one frame (deterministic: no timings). Angles in degrees in the joint's axis order,
// quaternions [w, x, y, z].
std::string TrackedFrameToJson(const KinematicModel& model, const TrackedFrame& frame);
void SaveTrackedFrame(const KinematicModel& model, const TrackedFrame& frame, const std::string& path);
// Reads a pose file back against the model it was written for: the pose, status and figures (per-segment
// samples and iteration counts are not stored). Throws InputError naming the file and the field, or when
// the joints do not match the model.
TrackedFrame ParseTrackedFrame(const KinematicModel& model, const std::string& json_text, const std::string& source);
TrackedFrame LoadTrackedFrame(const KinematicModel& model, const std::string& path);

// The frame's record for the frame runner and resume (session/frame_stage.h): every field of the fit
// that the summary uses, doubles as the shortest text that reads back to the same value, so that a
// resumed run writes the same summary as an uninterrupted one. (The pose file above is the rounded,
// documented exchange form.) FromRecord throws InputError naming `source`.
std::string TrackedFrameRecordJson(const TrackedFrame& frame);
TrackedFrame TrackedFrameFromRecord(const std::string& json_text, const std::string& source);

// What the summary records about the run.
struct TrackingRunInfo {
  std::string session;         // session folder
  std::string template_path;   // template file used
  TemplateProvenance provenance;
  double fps = 30.0;
  std::string options_json = "{}";  // the options used (a JSON object's text)
  double seconds = 0;          // wall-clock time of the run (0 = unknown)
};

// tracking.json (summary of every frame in order), joints.csv (frame,joint,x,y,z: world joint centres,
// metres) and angles.csv (frame,joint,axes,angle1_deg,angle2_deg,angle3_deg,qw,qx,qy,qz) in `dir`.
void WriteTrackingSummary(const KinematicModel& model, const std::vector<TrackedFrame>& frames,
                          const TrackingRunInfo& info, const std::string& dir);

}  // namespace hullcap
