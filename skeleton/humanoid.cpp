#include "skeleton/humanoid.h"

#include "common/input_error.h"

#include <cmath>

namespace hullcap {

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

HumanoidJointLayout J(const char* name, int parent, int primary_child, const char* axes, std::array<double, 3> lo,
                      std::array<double, 3> hi) {
  HumanoidJointLayout l;
  l.name = name;
  l.parent = parent;
  l.primary_child = primary_child;
  l.axes = axes;
  l.min_deg = lo;
  l.max_deg = hi;
  return l;
}

}  // namespace

const char* HumanoidJointName(HumanoidJoint j) {
  static const char* const kNames[kHumanoidJointCount] = {
      "Hips",     "Spine",       "Chest",     "Neck",      "Head",    "LeftArm", "LeftForeArm", "LeftHand",  "RightArm",
      "RightForeArm", "RightHand", "LeftUpLeg", "LeftLeg", "LeftFoot", "RightUpLeg", "RightLeg", "RightFoot"};
  const int i = int(j);
  return (i >= 0 && i < kHumanoidJointCount) ? kNames[i] : "?";
}

const std::vector<HumanoidJointLayout>& HumanoidLayout() {
  // Axes of a fixed frame: Z along the bone, X forward, Y = Z x X (to the performer's right for the
  // limbs hanging down and for the feet). A positive Y angle turns the bone's end towards +X: elbow
  // flexion, hip and shoulder flexion, forward bending of the spine and neck; knee flexion is negative.
  // Hips use flexion first (YXZ) so the Euler singularity sits at 90 degrees of abduction, beyond the
  // limit (squats flex the hip beyond 90). Shoulders move through every Euler singularity, so
  // their limits are left open; hinges and the spine carry the limits that matter.
  // Hip and ankle limits cover trained performers, not only the clinical ranges (hip extension 30,
  // abduction 45, plantar flexion 50 degrees): a dancer's leap or split takes the hip to about 60 of
  // extension and 75 of abduction, a pointed foot the ankle to about 85 of plantar flexion. A limit
  // tighter than the performer leaves the fit at the limit, the limb off by the difference.
  static const std::vector<HumanoidJointLayout> kLayout = {
      J("Hips", -1, 1, "ZYX", {-180, -180, -180}, {180, 180, 180}),
      J("Spine", 0, 2, "XYZ", {-40, -35, -45}, {40, 60, 45}),
      J("Chest", 1, 3, "XYZ", {-35, -30, -40}, {35, 50, 40}),
      J("Neck", 2, 4, "XYZ", {-45, -50, -70}, {45, 60, 70}),
      J("Head", 3, -1, "XYZ", {-35, -45, -50}, {35, 45, 50}),
      J("LeftArm", 2, 6, "XYZ", {-180, -180, -180}, {180, 180, 180}),
      J("LeftForeArm", 5, 7, "Y", {-10, 0, 0}, {160, 0, 0}),
      J("LeftHand", 6, -1, "XYZ", {-45, -85, -100}, {45, 85, 100}),
      J("RightArm", 2, 9, "XYZ", {-180, -180, -180}, {180, 180, 180}),
      J("RightForeArm", 8, 10, "Y", {-10, 0, 0}, {160, 0, 0}),
      J("RightHand", 9, -1, "XYZ", {-45, -85, -100}, {45, 85, 100}),
      J("LeftUpLeg", 0, 12, "YXZ", {-60, -75, -70}, {150, 75, 70}),
      J("LeftLeg", 11, 13, "Y", {-160, 0, 0}, {10, 0, 0}),
      J("LeftFoot", 12, -1, "XYZ", {-45, -85, -45}, {45, 60, 45}),
      J("RightUpLeg", 0, 15, "YXZ", {-60, -75, -70}, {150, 75, 70}),
      J("RightLeg", 14, 16, "Y", {-160, 0, 0}, {10, 0, 0}),
      J("RightFoot", 15, -1, "XYZ", {-45, -85, -45}, {45, 60, 45}),
  };
  return kLayout;
}

Eigen::Matrix3d FixedFrameForBone(const Eigen::Vector3d& bone, const Eigen::Vector3d& forward, const Eigen::Vector3d& up) {
  const Eigen::Vector3d z = bone.normalized();
  Eigen::Vector3d ref = forward.normalized();
  if (std::abs(z.dot(ref)) > std::cos(45.0 * kDeg)) ref = up.normalized();
  const Eigen::Vector3d x = (ref - ref.dot(z) * z).normalized();
  Eigen::Matrix3d R;
  R.col(0) = x;
  R.col(1) = z.cross(x);
  R.col(2) = z;
  return R;
}

KinematicModel HingeAxesAcrossTheBend(const KinematicModel& km, double min_bend_deg) {
  std::vector<JointDefinition> joints(std::size_t(km.JointCount()));
  for (int j = 0; j < km.JointCount(); ++j) {
    joints[std::size_t(j)] = km.joint(j);
    const int p = km.parent(j);
    if (p < 0 || km.DofCount(j) != 1 || (km.axes(j)[0] != 'X' && km.axes(j)[0] != 'Y')) continue;
    const Eigen::Matrix3d R = km.world_from_fixed_neutral(j).linear();
    const Eigen::Vector3d z = R.col(2), u = km.world_from_fixed_neutral(p).linear().col(2);
    Eigen::Vector3d across = u.cross(z);
    if (across.norm() < std::sin(min_bend_deg * 3.14159265358979323846 / 180)) continue;
    const int h = km.axes(j)[0] == 'X' ? 0 : 1;
    across.normalize();
    if (across.dot(R.col(h)) < 0) across = -across;
    Eigen::Matrix3d F;
    F.col(2) = z;
    F.col(h) = across;
    if (h == 1)
      F.col(0) = across.cross(z);
    else
      F.col(1) = z.cross(across);
    joints[std::size_t(j)].world_from_fixed = F;
  }
  return KinematicModel::Build(joints, "hinge axes across the bend");
}

HumanoidLandmarks LandmarksOf(const KinematicModel& m, const Eigen::Vector3d& forward, const Eigen::Vector3d& up) {
  if (m.JointCount() != kHumanoidJointCount) throw InputError("humanoid landmarks: the model is not the 17-joint body.");
  HumanoidLandmarks lm;
  for (int i = 0; i < kHumanoidJointCount; ++i) lm.joint_centre[std::size_t(i)] = m.joint(i).origin;
  auto end = [&](HumanoidJoint j) { return Eigen::Vector3d(m.world_from_fixed_neutral(int(j)) * m.BoneEndLocal(int(j))); };
  lm.head_top = end(HumanoidJoint::kHead);
  lm.left_hand_end = end(HumanoidJoint::kLeftHand);
  lm.right_hand_end = end(HumanoidJoint::kRightHand);
  lm.left_toe = end(HumanoidJoint::kLeftFoot);
  lm.right_toe = end(HumanoidJoint::kRightFoot);
  lm.forward = forward;
  lm.up = up;
  return lm;
}

KinematicModel BuildHumanoidModel(const HumanoidLandmarks& lm, const std::vector<HumanoidJointLayout>& layout) {
  if (int(layout.size()) != kHumanoidJointCount) throw InputError("humanoid layout: expected 17 joints.");
  if (!lm.forward.allFinite() || !lm.up.allFinite() || lm.forward.norm() < 1e-9 || lm.up.norm() < 1e-9 ||
      lm.forward.normalized().cross(lm.up.normalized()).norm() < 0.5)
    throw InputError("humanoid landmarks: 'forward' and 'up' must be finite and far from parallel.");
  std::vector<JointDefinition> defs(kHumanoidJointCount);
  for (int i = 0; i < kHumanoidJointCount; ++i) {
    const HumanoidJointLayout& l = layout[i];
    JointDefinition& d = defs[i];
    d.name = l.name;
    d.parent = l.parent;
    d.axes = l.axes;
    for (int k = 0; k < 3; ++k) d.limits[k] = JointLimit{l.min_deg[k] * kDeg, l.max_deg[k] * kDeg};
    d.origin = lm.joint_centre[i];
    Eigen::Vector3d end;
    if (l.primary_child >= 0) {
      end = lm.joint_centre[l.primary_child];
    } else if (l.name == "Head") {
      end = lm.head_top;
    } else if (l.name == "LeftHand") {
      end = lm.left_hand_end;
    } else if (l.name == "RightHand") {
      end = lm.right_hand_end;
    } else if (l.name == "LeftFoot") {
      end = lm.left_toe;
    } else {
      end = lm.right_toe;
    }
    if (!d.origin.allFinite() || !end.allFinite())
      throw InputError("humanoid landmarks: joint '" + l.name + "' has a non-finite centre or bone end.");
    const Eigen::Vector3d bone = end - d.origin;
    if (bone.norm() < 1e-3)
      throw InputError("humanoid landmarks: joint '" + l.name + "' has a bone shorter than 1 mm.");
    d.bone_length = bone.norm();
    d.world_from_fixed = FixedFrameForBone(bone, lm.forward, lm.up);
  }
  return KinematicModel::Build(std::move(defs), "humanoid model");
}

}  // namespace hullcap
