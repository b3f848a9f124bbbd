#include "skeleton/forward_kinematics.h"

#include "skeleton/joint_rotation.h"

namespace hullcap {

void ForwardKinematics(const KinematicModel& model, const BodyPose& pose,
                       std::vector<Eigen::Isometry3d>* world_from_joint) {
  const int n = model.JointCount();
  world_from_joint->resize(n);
  for (int i = 0; i < n; ++i) {
    Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
    motion.linear() = MotionRotation(model, pose, i);
    if (i == 0) {
      Eigen::Isometry3d root = Eigen::Isometry3d::Identity();
      root.linear() = model.world_from_fixed_neutral(0).linear();
      root.translation() = pose.root_position;
      (*world_from_joint)[0] = root * motion;
    } else {
      (*world_from_joint)[i] = (*world_from_joint)[model.parent(i)] * model.parent_from_fixed(i) * motion;
    }
  }
}

std::vector<Eigen::Isometry3d> ForwardKinematics(const KinematicModel& model, const BodyPose& pose) {
  std::vector<Eigen::Isometry3d> out;
  ForwardKinematics(model, pose, &out);
  return out;
}

Eigen::Isometry3d SegmentMotion(const KinematicModel& model, const std::vector<Eigen::Isometry3d>& world_from_joint,
                                int i) {
  return world_from_joint[i] * model.world_from_fixed_neutral(i).inverse(Eigen::Isometry);
}

Eigen::Vector3d BoneEndWorld(const KinematicModel& model, const std::vector<Eigen::Isometry3d>& world_from_joint,
                             int i) {
  return world_from_joint[i] * model.BoneEndLocal(i);
}

Eigen::Vector3d BoneDirectionWorld(const std::vector<Eigen::Isometry3d>& world_from_joint, int i) {
  return world_from_joint[i].linear().col(2);
}

BodyPose PoseFromWorldRotations(const KinematicModel& model, const Eigen::Vector3d& root_position,
                                const std::vector<Eigen::Matrix3d>& world_R) {
  BodyPose pose = NeutralPose(model);
  pose.root_position = root_position;
  std::vector<Eigen::Matrix3d> achieved(model.JointCount());
  for (int i = 0; i < model.JointCount(); ++i) {
    const Eigen::Matrix3d parent_R =
        i == 0 ? Eigen::Matrix3d::Identity() : Eigen::Matrix3d(achieved[model.parent(i)]);
    const Eigen::Matrix3d fixed = model.parent_from_fixed(i).linear();
    const Eigen::Matrix3d local = (parent_R * fixed).transpose() * world_R[i];
    pose.angles[i] = AnglesFromRotation(model.axes(i), local);
    achieved[i] = parent_R * fixed * RotationFromAngles(model.axes(i), pose.angles[i]);
  }
  return pose;
}

}  // namespace hullcap
