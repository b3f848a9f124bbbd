// The kinematic body model: a tree of joints, each with a fixed frame (its placement in the neutral
// pose) and a motion rotation about that frame's axes (docs/skeleton.md). An immutable model in the
// Pinocchio sense: built once, validated, never changed by an algorithm; a pose (BodyPose) is
// per-frame data. Joints are ordered so that parent(i) < i, which makes forward kinematics one loop.
//
// Frames (the hierarchical ICP paper, section 3.1): a joint's fixed frame M_R has its origin at the
// anatomical joint centre, Z along the bone (towards the bone's end), X along the person's viewing
// direction (orthogonalised), Y = Z x X (right-handed). A joint "is" the segment it moves: joint
// "LeftForeArm" sits at the elbow and moves the forearm. The root joint additionally translates.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <string>
#include <vector>

namespace hullcap {

// Range of one rotation angle, radians.
struct JointLimit {
  double min = -3.14159265358979323846;
  double max = 3.14159265358979323846;
  bool Contains(double angle, double tolerance = 0.0) const {
    return angle >= min - tolerance && angle <= max + tolerance;
  }
};

// One joint as given to KinematicModel::Build: everything in world coordinates of the neutral pose.
struct JointDefinition {
  std::string name;
  int parent = -1;  // index of the parent joint, < own index; -1 only for joint 0 (the root)
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();                // joint centre, world metres
  Eigen::Matrix3d world_from_fixed = Eigen::Matrix3d::Identity();  // columns: the X, Y, Z axes
  std::string axes = "XYZ";         // rotational DOF about fixed-frame axes, in composition order
  std::array<JointLimit, 3> limits;  // radians, limits[k] for axes[k]
  double bone_length = 0.0;         // metres, from the joint centre along +Z to the bone's end; > 0
};

class KinematicModel {
 public:
  KinematicModel() = default;  // an empty model (JointCount() == 0)

  // Validates and builds. Throws InputError naming `source`, the joint and the field when: there
  // are no joints, a name is empty or repeated, parent(i) >= i or joint 0 has a parent or another
  // joint has none, world_from_fixed is not a rotation (orthonormal, det +1, to 1e-6), the axes are
  // not 1..3 distinct letters of "XYZ" (the root needs all three), a limit has min > max or a
  // non-finite value, or bone_length is not positive and finite.
  static KinematicModel Build(std::vector<JointDefinition> joints, const std::string& source = "kinematic model");

  int JointCount() const { return int(joints_.size()); }
  const JointDefinition& joint(int i) const { return joints_[i]; }
  const std::string& name(int i) const { return joints_[i].name; }
  int parent(int i) const { return joints_[i].parent; }
  const std::vector<int>& children(int i) const { return children_[i]; }
  const std::string& axes(int i) const { return joints_[i].axes; }
  int DofCount(int i) const { return int(joints_[i].axes.size()); }
  double bone_length(int i) const { return joints_[i].bone_length; }
  // Joint index by name, or -1.
  int Find(const std::string& name) const;
  // Depth in the tree (root = 0).
  int depth(int i) const { return depth_[i]; }
  // True when `ancestor` is on the path from i to the root (i itself excluded).
  bool IsAncestor(int ancestor, int i) const;

  // parent_from_fixed: the fixed frame of joint i in its parent's moving frame (M_R of the paper);
  // for the root: world_from_fixed of the neutral pose.
  const Eigen::Isometry3d& parent_from_fixed(int i) const { return parent_from_fixed_[i]; }
  // World placement of joint i's fixed frame in the neutral pose.
  const Eigen::Isometry3d& world_from_fixed_neutral(int i) const { return world_from_fixed_[i]; }
  // The end of joint i's bone in its own frame: (0, 0, bone_length).
  Eigen::Vector3d BoneEndLocal(int i) const { return Eigen::Vector3d(0, 0, joints_[i].bone_length); }

  // Joints in fitting order: by depth, then index (every parent before its children).
  const std::vector<int>& BreadthFirstOrder() const { return breadth_first_; }

 private:
  std::vector<JointDefinition> joints_;
  std::vector<std::vector<int>> children_;
  std::vector<int> depth_;
  std::vector<Eigen::Isometry3d> parent_from_fixed_;
  std::vector<Eigen::Isometry3d> world_from_fixed_;
  std::vector<int> breadth_first_;
};

}  // namespace hullcap
