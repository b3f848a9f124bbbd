#include "skeleton/joint_rotation.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace hullcap {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Angle of the rotation about axis i closest to R: maximises trace(R_i(t)^T R), which is
// cos(t) * (trace(R) - R_ii) + sin(t) * (R_kj - R_jk) + R_ii for (i, j, k) cyclic.
double BestSingleAxisAngle(int i, const Eigen::Matrix3d& R) {
  const int j = (i + 1) % 3, k = (i + 2) % 3;
  const double c = R.trace() - R(i, i);
  const double s = R(k, j) - R(j, k);
  if (std::abs(c) < 1e-300 && std::abs(s) < 1e-300) return 0.0;
  return std::atan2(s, c);
}

// Tait-Bryan decomposition R = R_i(a) R_j(b) R_k(c) for distinct axes i, j, k.
Eigen::Vector3d ThreeAxisAngles(int i, int j, int k, const Eigen::Matrix3d& R) {
  // +1 for the cyclic orders (XYZ, YZX, ZXY), -1 for the others.
  const double sign = ((j - i + 3) % 3 == 1) ? 1.0 : -1.0;
  const double sb = std::clamp(sign * R(i, k), -1.0, 1.0);
  Eigen::Vector3d out;
  out[1] = std::asin(sb);
  if (std::abs(sb) < 1.0 - 1e-12) {
    out[0] = std::atan2(-sign * R(j, k), R(k, k));
    out[2] = std::atan2(-sign * R(i, j), R(i, i));
  } else {
    // Gimbal lock: only a +/- c is determined; put it all in a.
    out[2] = 0.0;
    out[0] = std::atan2(sign * R(k, j), R(j, j));
  }
  return out;
}

}  // namespace

bool ValidJointAxes(const std::string& axes) {
  if (axes.empty() || axes.size() > 3) return false;
  bool seen[3] = {false, false, false};
  for (char c : axes) {
    const int i = AxisIndex(c);
    if (i < 0 || seen[i]) return false;
    seen[i] = true;
  }
  return true;
}

int AxisIndex(char axis) {
  switch (axis) {
    case 'X': return 0;
    case 'Y': return 1;
    case 'Z': return 2;
    default: return -1;
  }
}

Eigen::Matrix3d AxisRotation(int axis_index, double angle) {
  return Eigen::AngleAxisd(angle, Eigen::Vector3d::Unit(axis_index)).toRotationMatrix();
}

Eigen::Matrix3d RotationFromAngles(const std::string& axes, const Eigen::Vector3d& angles) {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  for (std::size_t k = 0; k < axes.size() && k < 3; ++k) R = R * AxisRotation(AxisIndex(axes[k]), angles[int(k)]);
  return R;
}

Eigen::Vector3d AnglesFromRotation(const std::string& axes, const Eigen::Matrix3d& R) {
  Eigen::Vector3d out = Eigen::Vector3d::Zero();
  if (axes.size() == 3) return ThreeAxisAngles(AxisIndex(axes[0]), AxisIndex(axes[1]), AxisIndex(axes[2]), R);
  if (axes.size() == 1) {
    out[0] = BestSingleAxisAngle(AxisIndex(axes[0]), R);
    return out;
  }
  if (axes.size() == 2) {
    const int a = AxisIndex(axes[0]), b = AxisIndex(axes[1]);
    const int c = 3 - a - b;
    // Start from the exact three-axis decomposition with the missing axis last, then alternate the
    // closed-form one-axis optimum of each angle given the other (monotone in the trace).
    const Eigen::Vector3d full = ThreeAxisAngles(a, b, c, R);
    double ta = full[0], tb = full[1];
    for (int it = 0; it < 100; ++it) {
      const double nb = BestSingleAxisAngle(b, AxisRotation(a, ta).transpose() * R);
      const double na = BestSingleAxisAngle(a, R * AxisRotation(b, nb).transpose());
      const bool done = std::abs(na - ta) < 1e-13 && std::abs(nb - tb) < 1e-13;
      ta = na;
      tb = nb;
      if (done) break;
    }
    out[0] = ta;
    out[1] = tb;
  }
  return out;
}

double RotationAngleBetween(const Eigen::Matrix3d& A, const Eigen::Matrix3d& B) {
  const Eigen::Matrix3d D = A.transpose() * B;
  // atan2 form is accurate near 0 and pi, unlike acos((trace - 1) / 2).
  const Eigen::Vector3d axis(D(2, 1) - D(1, 2), D(0, 2) - D(2, 0), D(1, 0) - D(0, 1));
  return std::atan2(0.5 * axis.norm(), 0.5 * (D.trace() - 1.0));
}

double WrapAngle(double radians) {
  double a = std::fmod(radians + kPi, 2.0 * kPi);
  if (a <= 0) a += 2.0 * kPi;
  return a - kPi;
}

}  // namespace hullcap
