#include "icp/coarse_rotations.h"

#include "skeleton/joint_rotation.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace hullcap {

namespace {
constexpr double kPi = 3.14159265358979323846;
}  // namespace

std::vector<Eigen::Matrix3d> CoarseRotations(const KinematicModel& km, int j, const CoarseGridSpec& spec) {
  std::vector<Eigen::Matrix3d> out;
  const int directions = spec.directions;
  const double margin = spec.limit_margin_degrees * kPi / 180;
  auto within = [&](const Eigen::Matrix3d& R) {
    const Eigen::Vector3d a = AnglesFromRotation(km.axes(j), R);
    for (int k = 0; k < km.DofCount(j); ++k)
      if (!km.joint(j).limits[k].Contains(a[k], margin)) return false;
    // The DOF set must reach R itself (a two-axis joint may not).
    return RotationAngleBetween(RotationFromAngles(km.axes(j), a), R) < margin;
  };
  // A hinge's child is fitted with three DOF too (the surplus goes to the parent afterwards), and the
  // parent's twist may be off, so besides the hinge sweep every direction is a candidate.
  const bool hinge = km.DofCount(j) == 1;
  if (hinge) {
    const JointLimit& l = km.joint(j).limits[0];
    const int h = AxisIndex(km.axes(j)[0]);
    const double step = spec.hinge_step_degrees * kPi / 180;
    for (double a = l.min; a <= l.max + 1e-9; a += step) out.push_back(AxisRotation(h, a));
  }
  const double golden = kPi * (3.0 - std::sqrt(5.0));
  for (int k = 0; k < directions; ++k) {
    const double z = 1.0 - 2.0 * (k + 0.5) / directions;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const Eigen::Vector3d u(r * std::cos(golden * k), r * std::sin(golden * k), z);
    const Eigen::Matrix3d R = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), u).toRotationMatrix();
    if (hinge || within(R)) out.push_back(R);
  }
  return out;
}

}  // namespace hullcap
