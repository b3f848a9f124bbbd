// The standard hullcap body: 17 joints in five chains from the pelvis (torso-head, two arms, two
// legs), with the DOFs and default joint limits of docs/skeleton.md, and the construction of a
// KinematicModel from joint centres measured in a neutral (scan) pose.
//
//   0 Hips (root, 6 DOF)  1 Spine  2 Chest  3 Neck  4 Head
//   5 LeftArm  6 LeftForeArm  7 LeftHand     8 RightArm  9 RightForeArm  10 RightHand     (parent of 5, 8: Chest)
//   11 LeftUpLeg 12 LeftLeg 13 LeftFoot      14 RightUpLeg 15 RightLeg 16 RightFoot       (parent of 11, 14: Hips)
//
// Joint origins are anatomical joint centres: Hips = pelvis centre (midpoint of the hip joint
// centres), Spine = lumbar joint, Chest = thoracic joint, Neck = base of the neck, Head = head-neck
// joint, LeftArm = shoulder, LeftForeArm = elbow, LeftHand = wrist, LeftUpLeg = hip, LeftLeg = knee,
// LeftFoot = ankle. "Left" is the performer's left.
#pragma once

#include "skeleton/kinematic_model.h"

#include <Eigen/Core>

#include <array>
#include <string>
#include <vector>

namespace hullcap {

enum class HumanoidJoint : int {
  kHips = 0, kSpine, kChest, kNeck, kHead,
  kLeftArm, kLeftForeArm, kLeftHand,
  kRightArm, kRightForeArm, kRightHand,
  kLeftUpLeg, kLeftLeg, kLeftFoot,
  kRightUpLeg, kRightLeg, kRightFoot,
  kCount
};
constexpr int kHumanoidJointCount = int(HumanoidJoint::kCount);
const char* HumanoidJointName(HumanoidJoint j);  // "Hips", "Spine", ..., "RightFoot"

// One joint of the layout: topology, DOFs and default limits (degrees, relative to the neutral pose).
struct HumanoidJointLayout {
  std::string name;
  int parent = -1;
  int primary_child = -1;          // the child the bone points at (its Z axis); -1 for end effectors
  std::string axes;                // rotation axes in composition order
  std::array<double, 3> min_deg{-180, -180, -180};
  std::array<double, 3> max_deg{180, 180, 180};
};
// The standard layout, indexed by HumanoidJoint.
const std::vector<HumanoidJointLayout>& HumanoidLayout();

// What a skeleton fitter measures in the neutral pose, world metres.
struct HumanoidLandmarks {
  std::array<Eigen::Vector3d, kHumanoidJointCount> joint_centre;
  // Distal ends of the end effectors' bones: top of the head, hand tips, toe tips.
  Eigen::Vector3d head_top = Eigen::Vector3d::Zero();
  Eigen::Vector3d left_hand_end = Eigen::Vector3d::Zero(), right_hand_end = Eigen::Vector3d::Zero();
  Eigen::Vector3d left_toe = Eigen::Vector3d::Zero(), right_toe = Eigen::Vector3d::Zero();
  Eigen::Vector3d forward = Eigen::Vector3d::UnitY();  // the performer's viewing direction (world)
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();       // world up
};

// The fixed frame of a bone: Z along `bone`, X along `forward` made orthogonal to Z, Y = Z x X. When
// the bone is within 45 degrees of `forward` (the feet), X is taken from `up` instead.
Eigen::Matrix3d FixedFrameForBone(const Eigen::Vector3d& bone, const Eigen::Vector3d& forward,
                                  const Eigen::Vector3d& up);

// Builds the model: bones from each joint centre to its primary child (or the given end), frames by
// FixedFrameForBone, DOFs and limits from `layout`. Throws InputError naming the joint when a bone
// has (near) zero length or a landmark is not finite.
KinematicModel BuildHumanoidModel(const HumanoidLandmarks& landmarks,
                                  const std::vector<HumanoidJointLayout>& layout = HumanoidLayout());

// A scan held with bent elbows or knees shows each hinge's true axis: across the bend, square to
// both bones. The layout's frames take a bone's X from the performer's forward, which for a forearm
// bent forwards from an arm held out to the side leaves the axis 20-25 degrees off that (and a
// straight arm out of the hinge's reach). Every one-axis hinge bent by more than `min_bend_deg` gets
// its axis across the bend: the frame turned about its own bone; Z, the origin and the limits stay.
KinematicModel HingeAxesAcrossTheBend(const KinematicModel& model, double min_bend_deg = 10.0);

// The landmarks a standard-body model was built from (its neutral joint centres, the bone ends of
// head, hands and feet), with the given viewing direction and up: edit them and build again to move
// joints. Throws InputError when the model is not the 17-joint standard body.
HumanoidLandmarks LandmarksOf(const KinematicModel& model, const Eigen::Vector3d& forward, const Eigen::Vector3d& up);

}  // namespace hullcap
