// A pose of a KinematicModel: per-frame data (the model's q). The root's position in the world and
// every joint's motion angles about the axes of its fixed frame (joint_rotation.h).
#pragma once

#include "skeleton/kinematic_model.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <string>
#include <vector>

namespace hullcap {

struct BodyPose {
  // World position of the root joint's centre (the pelvis centre), metres.
  Eigen::Vector3d root_position = Eigen::Vector3d::Zero();
  // angles[i][k]: radians about axis model.axes(i)[k] of joint i's fixed frame; entries beyond
  // DofCount(i) are 0. The root's three angles turn it about its own fixed frame.
  std::vector<Eigen::Vector3d> angles;
};

// The neutral pose (the pose the model was built in): root at its neutral origin, all angles 0.
BodyPose NeutralPose(const KinematicModel& model);

// Throws InputError (naming `source`) when the pose does not fit the model: wrong number of joints,
// non-finite values, or a non-zero angle on an axis the joint does not have.
void CheckPoseFitsModel(const KinematicModel& model, const BodyPose& pose, const std::string& source);

// Motion rotation of joint i (the paper's M_B): RotationFromAngles(axes(i), angles[i]).
Eigen::Matrix3d MotionRotation(const KinematicModel& model, const BodyPose& pose, int i);
Eigen::Quaterniond MotionQuaternion(const KinematicModel& model, const BodyPose& pose, int i);

// True when every angle is within its joint limit (+- tolerance radians). On false, `*violation`
// (if given) names the first joint, axis and value in degrees.
bool WithinLimits(const KinematicModel& model, const BodyPose& pose, double tolerance = 1e-9,
                  std::string* violation = nullptr);
// Clamps every angle into its limits; returns the number of angles changed.
int ClampToLimits(const KinematicModel& model, BodyPose* pose);

}  // namespace hullcap
