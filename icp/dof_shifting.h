// DOF post-processing of the hierarchical ICP (the paper's section 3.2): the ICP estimates a full
// rotation (3 DOF) for every joint; a joint that has fewer DOFs (elbow, knee: one) cannot carry the
// rest, so it is shifted to the parent, which must be responsible for it. Then joint limits hold.
//
// For a joint i with fewer than three axes whose parent p has three axes and no other child, the
// parent is turned about its own bone axis (the line from p's centre through i's centre, so i's
// centre stays put) by phi, and i gets the angles theta of its own axes, together minimising
//     direction_weight * |bone direction of i - estimated direction|^2 + |R_i - estimated R_i|_F^2
// over (phi, theta) with the joint limits as a penalty. When the estimate is reachable (it came
// from a pose of the model) both terms vanish and the world placements are reproduced exactly. Any
// other joint takes the closest rotation its axes allow. Joints are processed root to leaves, each
// from its parent's final placement, so children keep their estimated world rotations where they can.
#pragma once

#include "skeleton/body_pose.h"
#include "skeleton/kinematic_model.h"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace hullcap {

struct DofShiftOptions {
  // >= 0: weight of a bone's direction against its whole rotation. Large: the direction (what the hull
  // shows) wins; the rotation only decides what the direction leaves open (a straight limb's twist).
  double direction_weight = 1000.0;
  bool enforce_limits = true;     // clamp every angle into its joint limit (penalised while shifting)
  std::string Check() const;      // empty when valid, else a sentence naming the field
};

struct DofShiftReport {
  int shifted_joints = 0;              // joints whose surplus rotation moved to their parent
  int clamped_angles = 0;              // angles that had to be clamped into their limits
  double max_direction_change = 0;     // radians: the largest change of a bone direction from the estimate
  std::string worst_joint;             // the joint of max_direction_change
};

// world_R[i]: estimated world rotation of joint i's moving frame; root_position: the root's centre.
BodyPose ShiftDofsToParents(const KinematicModel& model, const Eigen::Vector3d& root_position,
                            const std::vector<Eigen::Matrix3d>& world_R, const DofShiftOptions& options = {},
                            DofShiftReport* report = nullptr);

}  // namespace hullcap
