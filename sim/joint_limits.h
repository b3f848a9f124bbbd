// Human joint limits of the simulated body, per segment, as swing-twist ranges: a local rotation
// is split into a twist about the bone's rest axis and a swing (rotation vector perpendicular to
// it) with two components about fixed axes of the parent's rest frame. Every motion of the
// simulator stays inside this table; tests check it frame by frame.
//
// Rest frames are the world axes (X = performer's left, Y = back, Z = up; docs/simulator.md).
// Signs of the swing components (radians):
//   trunk, neck, head   swing X > 0 bends forward, swing Y > 0 bends towards the left (+X)
//   upper arm, thigh    swing X < 0 raises the limb forwards (flexion); swing Y < 0 moves the
//                       left limb out to the side (abduction), swing Y > 0 the right limb
//   forearm             swing X < 0 bends the elbow
//   shin                swing X > 0 bends the knee
//   foot                twist about Y; swing X > 0 points the toes down, swing Z turns them sideways
#pragma once

#include "sim/performer.h"

#include <Eigen/Geometry>

#include <string>

namespace hullcap::sim {

struct JointLimit {
  Eigen::Vector3d twist_axis = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d swing_axis[2] = {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY()};
  double swing_min[2] = {0, 0}, swing_max[2] = {0, 0};  // radians
  double twist_min = 0, twist_max = 0;                  // radians
};
const JointLimit& SegmentJointLimit(SimSegment s);

struct SwingTwist {
  double swing[2] = {0, 0};  // components of the swing rotation vector, radians
  double twist = 0;          // radians, (-pi, pi]
};
// q = swing * twist with the segment's axes.
SwingTwist DecomposeSwingTwist(SimSegment s, const Eigen::Quaterniond& local_rotation);
Eigen::Quaterniond ComposeSwingTwist(SimSegment s, double swing0, double swing1, double twist);

// Empty when the rotation is within the limits (plus tolerance, radians); otherwise a sentence
// naming the segment, the angle and the range in degrees.
std::string CheckJointLimit(SimSegment s, const Eigen::Quaterniond& local_rotation, double tolerance = 1e-6);

}  // namespace hullcap::sim
