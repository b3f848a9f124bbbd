#include "skeleton/body_pose.h"

#include "common/input_error.h"
#include "skeleton/joint_rotation.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace hullcap {

BodyPose NeutralPose(const KinematicModel& model) {
  BodyPose p;
  if (model.JointCount() > 0) p.root_position = model.joint(0).origin;
  p.angles.assign(model.JointCount(), Eigen::Vector3d::Zero());
  return p;
}

void CheckPoseFitsModel(const KinematicModel& model, const BodyPose& pose, const std::string& source) {
  if (int(pose.angles.size()) != model.JointCount())
    throw InputError(source + ": the pose has " + std::to_string(pose.angles.size()) + " joints, the model " +
                     std::to_string(model.JointCount()) + ".");
  if (!pose.root_position.allFinite()) throw InputError(source + ": the root position is not finite.");
  for (int i = 0; i < model.JointCount(); ++i) {
    if (!pose.angles[i].allFinite())
      throw InputError(source + ": the angles of joint '" + model.name(i) + "' are not finite.");
    for (int k = model.DofCount(i); k < 3; ++k)
      if (pose.angles[i][k] != 0.0)
        throw InputError(source + ": joint '" + model.name(i) + "' has only " + std::to_string(model.DofCount(i)) +
                         " rotation axes but angle " + std::to_string(k) + " is set.");
  }
}

Eigen::Matrix3d MotionRotation(const KinematicModel& model, const BodyPose& pose, int i) {
  return RotationFromAngles(model.axes(i), pose.angles[i]);
}

Eigen::Quaterniond MotionQuaternion(const KinematicModel& model, const BodyPose& pose, int i) {
  return Eigen::Quaterniond(MotionRotation(model, pose, i)).normalized();
}

bool WithinLimits(const KinematicModel& model, const BodyPose& pose, double tolerance, std::string* violation) {
  for (int i = 0; i < model.JointCount(); ++i) {
    for (int k = 0; k < model.DofCount(i); ++k) {
      const JointLimit& l = model.joint(i).limits[k];
      const double a = pose.angles[i][k];
      if (!l.Contains(a, tolerance)) {
        if (violation) {
          char buf[256];
          std::snprintf(buf, sizeof buf, "joint '%s' axis %c: %.2f deg outside [%.2f, %.2f] deg", model.name(i).c_str(),
                        model.axes(i)[k], a * 180 / M_PI, l.min * 180 / M_PI, l.max * 180 / M_PI);
          *violation = buf;
        }
        return false;
      }
    }
  }
  return true;
}

int ClampToLimits(const KinematicModel& model, BodyPose* pose) {
  int changed = 0;
  for (int i = 0; i < model.JointCount(); ++i) {
    for (int k = 0; k < model.DofCount(i); ++k) {
      const JointLimit& l = model.joint(i).limits[k];
      double& a = pose->angles[i][k];
      const double c = std::clamp(a, l.min, l.max);
      if (c != a) {
        a = c;
        ++changed;
      }
    }
  }
  return changed;
}

}  // namespace hullcap
