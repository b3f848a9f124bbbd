#include "sim/joint_limits.h"

#include <array>
#include <cmath>
#include <cstdio>

namespace hullcap::sim {

namespace {
constexpr double kDeg = 3.14159265358979323846 / 180.0;

JointLimit Limit(Eigen::Vector3d twist, Eigen::Vector3d s0, Eigen::Vector3d s1, double s0min, double s0max, double s1min,
                 double s1max, double tmin, double tmax) {
  JointLimit l;
  l.twist_axis = twist;
  l.swing_axis[0] = s0;
  l.swing_axis[1] = s1;
  l.swing_min[0] = s0min * kDeg;
  l.swing_max[0] = s0max * kDeg;
  l.swing_min[1] = s1min * kDeg;
  l.swing_max[1] = s1max * kDeg;
  l.twist_min = tmin * kDeg;
  l.twist_max = tmax * kDeg;
  return l;
}

const std::array<JointLimit, kSimSegmentCount>& Table() {
  static const std::array<JointLimit, kSimSegmentCount> table = [] {
    const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY(), Z = Eigen::Vector3d::UnitZ();
    std::array<JointLimit, kSimSegmentCount> t;
    auto set = [&](SimSegment s, const JointLimit& l) { t[int(s)] = l; };
    //                                   swing X        swing Y       twist   (degrees)
    set(SimSegment::kHips, Limit(Z, X, Y, -60, 60, -45, 45, -180, 180));  // whole-body orientation
    set(SimSegment::kSpine, Limit(Z, X, Y, -25, 45, -25, 25, -30, 30));
    set(SimSegment::kChest, Limit(Z, X, Y, -20, 35, -20, 20, -25, 25));
    set(SimSegment::kNeck, Limit(Z, X, Y, -40, 45, -30, 30, -50, 50));
    set(SimSegment::kHead, Limit(Z, X, Y, -35, 30, -25, 25, -30, 30));
    for (int side = 0; side < 2; ++side) {
      const bool left = side == 0;
      const int sh = int(left ? SimSegment::kLeftShoulder : SimSegment::kRightShoulder);
      t[sh] = Limit(Z, X, Y, -15, 15, -15, 15, -10, 10);
      t[sh + 1] = left ? Limit(Z, X, Y, -180, 60, -180, 30, -90, 90) : Limit(Z, X, Y, -180, 60, -30, 180, -90, 90);
      t[sh + 2] = Limit(Z, X, Y, -150, 2, -10, 10, -85, 85);
      t[sh + 3] = Limit(Z, X, Y, -75, 75, -30, 30, -10, 10);
      const int up = int(left ? SimSegment::kLeftUpLeg : SimSegment::kRightUpLeg);
      t[up] = left ? Limit(Z, X, Y, -125, 30, -45, 30, -45, 45) : Limit(Z, X, Y, -125, 30, -30, 45, -45, 45);
      t[up + 1] = Limit(Z, X, Y, -2, 150, -5, 5, -15, 15);
      t[up + 2] = Limit(Y, X, Z, -40, 50, -30, 30, -30, 30);
    }
    return t;
  }();
  return table;
}
}  // namespace

const JointLimit& SegmentJointLimit(SimSegment s) { return Table()[int(s)]; }

SwingTwist DecomposeSwingTwist(SimSegment s, const Eigen::Quaterniond& local_rotation) {
  const JointLimit& l = SegmentJointLimit(s);
  Eigen::Quaterniond q = local_rotation.normalized();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  SwingTwist r;
  const double p = q.vec().dot(l.twist_axis);
  Eigen::Quaterniond twist(q.w(), p * l.twist_axis.x(), p * l.twist_axis.y(), p * l.twist_axis.z());
  const double n = twist.norm();
  if (n < 1e-12) {
    twist = Eigen::Quaterniond::Identity();  // a half-turn swing: twist is undefined, call it 0
  } else {
    twist.coeffs() /= n;
    r.twist = 2.0 * std::atan2(p, q.w());
    if (r.twist > 3.14159265358979323846) r.twist -= 2 * 3.14159265358979323846;
  }
  Eigen::Quaterniond swing = q * twist.conjugate();
  if (swing.w() < 0) swing.coeffs() = -swing.coeffs();
  const double vn = swing.vec().norm();
  if (vn > 1e-15) {
    const Eigen::Vector3d rv = (2.0 * std::atan2(vn, swing.w()) / vn) * swing.vec();
    r.swing[0] = rv.dot(l.swing_axis[0]);
    r.swing[1] = rv.dot(l.swing_axis[1]);
  }
  return r;
}

Eigen::Quaterniond ComposeSwingTwist(SimSegment s, double swing0, double swing1, double twist) {
  const JointLimit& l = SegmentJointLimit(s);
  const Eigen::Vector3d rv = swing0 * l.swing_axis[0] + swing1 * l.swing_axis[1];
  const double angle = rv.norm();
  const Eigen::Quaterniond qs =
      angle > 0 ? Eigen::Quaterniond(Eigen::AngleAxisd(angle, rv / angle)) : Eigen::Quaterniond::Identity();
  return (qs * Eigen::Quaterniond(Eigen::AngleAxisd(twist, l.twist_axis))).normalized();
}

std::string CheckJointLimit(SimSegment s, const Eigen::Quaterniond& q, double tol) {
  const JointLimit& l = SegmentJointLimit(s);
  const SwingTwist st = DecomposeSwingTwist(s, q);
  char buf[200];
  auto out = [&](const char* what, double v, double lo, double hi) {
    std::snprintf(buf, sizeof buf, "%s %s %.2f deg outside [%.1f, %.1f] deg", SegmentName(s), what, v / kDeg,
                  lo / kDeg, hi / kDeg);
    return std::string(buf);
  };
  for (int a = 0; a < 2; ++a)
    if (st.swing[a] < l.swing_min[a] - tol || st.swing[a] > l.swing_max[a] + tol)
      return out(a == 0 ? "swing 1" : "swing 2", st.swing[a], l.swing_min[a], l.swing_max[a]);
  if (st.twist < l.twist_min - tol || st.twist > l.twist_max + tol) return out("twist", st.twist, l.twist_min, l.twist_max);
  return {};
}

}  // namespace hullcap::sim
