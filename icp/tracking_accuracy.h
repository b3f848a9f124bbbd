// Tracking accuracy against ground truth joint positions (a simulated session's
// ground_truth/joints.csv): per segment, the angle between the estimated and the true direction of
// the bone in the world frame (the global rotation error of "Stereo tracking ... skeleton extraction",
// Tables III/IV) and the joint-centre error.
#pragma once

#include "icp/tracking_io.h"
#include "skeleton/kinematic_model.h"

#include <Eigen/Core>

#include <map>
#include <string>
#include <vector>

namespace hullcap {

// frame -> joint name -> world position (metres).
using TruthJoints = std::map<int, std::map<std::string, Eigen::Vector3d>>;
// Reads ground_truth/joints.csv (header frame,joint,x,y,z). Throws InputError naming the file and line.
TruthJoints LoadTruthJoints(const std::string& path);

// A segment measured by the direction from one joint to another (names in both the model and the truth).
struct MeasuredSegment {
  std::string label;  // e.g. "left forearm"
  std::string from;   // proximal joint, e.g. "LeftForeArm"
  std::string to;     // distal joint or landmark, e.g. "LeftHand"
};
// Torso (Hips -> Neck), abdomen, chest, neck, head, upper arms, forearms, thighs, shins.
const std::vector<MeasuredSegment>& StandardMeasuredSegments();

struct SegmentAccuracy {
  std::string label;
  int frames = 0;
  double direction_rmse_deg = 0, direction_mean_deg = 0, direction_max_deg = 0;
};

struct JointAccuracy {
  std::string name;
  int frames = 0;
  double mean_cm = 0, max_cm = 0;
};

struct TrackingAccuracy {
  int frames = 0;                         // frames compared (fitted, with truth)
  std::vector<SegmentAccuracy> segments;  // StandardMeasuredSegments order
  std::vector<JointAccuracy> joints;      // model order
  double joint_centre_mean_cm = 0;        // over every joint and frame
  std::string Table() const;              // a plain-text table, one line per segment and joint
};

// Compares every frame that is not failed and has truth. Estimated positions: the frame's world joint
// placements; a distal landmark missing from the model (HeadTop) is the bone end of `from`.
TrackingAccuracy CompareWithTruth(const KinematicModel& model, const std::vector<TrackedFrame>& frames,
                                  const TruthJoints& truth, bool include_poor = true);

}  // namespace hullcap
