// Forward kinematics (the paper's eq. 1, P_G = prod_i M_R(i) M_B(i) P_L) and its inverse for
// orientations. One loop over the joints because parent(i) < i.
//
//   world_from_joint[root] = Translation(root_position) * Rotation(world_from_fixed_neutral(root)) * M_B(root)
//   world_from_joint[i]    = world_from_joint[parent(i)] * parent_from_fixed(i) * M_B(i)
//
// world_from_joint[i] is the placement of joint i's moving frame (its fixed frame turned by the motion
// rotation); in the neutral pose it equals world_from_fixed_neutral(i). A point p of segment i given in
// neutral world coordinates moves to SegmentMotion(i) * p.
#pragma once

#include "skeleton/body_pose.h"
#include "skeleton/kinematic_model.h"

#include <Eigen/Geometry>

#include <vector>

namespace hullcap {

// Fills world_from_joint (resized to JointCount()). The pose must fit the model.
void ForwardKinematics(const KinematicModel& model, const BodyPose& pose,
                       std::vector<Eigen::Isometry3d>* world_from_joint);
std::vector<Eigen::Isometry3d> ForwardKinematics(const KinematicModel& model, const BodyPose& pose);

// The rigid motion taking segment i from the neutral pose to the posed placement:
// world_from_joint[i] * world_from_fixed_neutral(i)^-1 (world to world).
Eigen::Isometry3d SegmentMotion(const KinematicModel& model, const std::vector<Eigen::Isometry3d>& world_from_joint,
                                int i);

// World position of the end of joint i's bone, and the unit direction of the bone (origin -> end).
Eigen::Vector3d BoneEndWorld(const KinematicModel& model, const std::vector<Eigen::Isometry3d>& world_from_joint, int i);
Eigen::Vector3d BoneDirectionWorld(const std::vector<Eigen::Isometry3d>& world_from_joint, int i);

// Inverse for orientations: the pose whose joints have the given world rotations (of their moving
// frames) and whose root is at root_position, with each motion rotation decomposed into the joint's
// axes (AnglesFromRotation: exact for 3-axis joints, the closest rotation in the DOF set otherwise;
// the children still get the rotations given for them). No limits are applied.
BodyPose PoseFromWorldRotations(const KinematicModel& model, const Eigen::Vector3d& root_position,
                                const std::vector<Eigen::Matrix3d>& world_R);

}  // namespace hullcap
