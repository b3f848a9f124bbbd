// CSV and JSON export of per-frame joint centres, joint angles and fit status (docs/formats.md).
#pragma once

#include "studio_app/export/animation_clip.h"

#include <string>
#include <vector>

namespace hullcap::exporting {

// One joint's angles at one frame, in the joint's own fixed frame and axis order.
struct JointAngles {
  int frame = 0;
  std::string joint;
  std::string axes;                 // the joint's axis order, e.g. "XYZ" or "Y" for a hinge
  std::vector<double> degrees;      // one per axis
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();  // the joint's motion rotation
};

// Fit status of a frame (from tracking).
struct FrameFit {
  int frame = 0;
  bool ok = true;
  std::string reason;        // empty when ok
  double residual_m = 0.0;   // RMS point distance, metres
  double inlier_ratio = 0.0;
};

// `frame,joint,x,y,z` in world metres (every joint of the clip, every frame).
void WriteJointCentresCsv(const AnimationClip& clip, const std::string& path);
// `frame,joint,axes,angle1_deg,angle2_deg,angle3_deg,qw,qx,qy,qz` (empty cells for missing axes).
void WriteJointAnglesCsv(const std::vector<JointAngles>& angles, const std::string& path);
// `frame,ok,reason,residual_m,inlier_ratio`.
void WriteFrameFitCsv(const std::vector<FrameFit>& fits, const std::string& path);
// One JSON document with all three, per frame.
void WriteMotionJson(const AnimationClip& clip, const std::vector<JointAngles>& angles,
                     const std::vector<FrameFit>& fits, const std::string& path);

}  // namespace hullcap::exporting
