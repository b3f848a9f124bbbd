#include "icp/dof_shifting.h"

#include "common/input_error.h"
#include "skeleton/forward_kinematics.h"
#include "skeleton/joint_rotation.h"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace hullcap {

std::string DofShiftOptions::Check() const {
  if (!(direction_weight >= 0)) return "'direction_weight' must be >= 0.";
  return "";
}

namespace {

constexpr double kLimitWeight = 1e4;

// The cost of placing joint i with parent rotation Wp (already including the parent's twist phi)
// and angles theta, against the estimate W, as a residual vector.
struct ShiftProblem {
  const KinematicModel* model;
  int i;
  Eigen::Matrix3d Wp0;  // parent's world rotation before the twist
  Eigen::Vector3d axis; // twist axis in the parent's moving frame (unit); zero when no twist is allowed
  Eigen::Matrix3d F;    // parent_from_fixed rotation of i
  Eigen::Matrix3d W;    // estimated world rotation of i
  double wdir;
  bool limits;

  int Params() const { return (axis.isZero() ? 0 : 1) + model->DofCount(i); }

  Eigen::Matrix3d Placement(const Eigen::VectorXd& v, Eigen::Vector3d* angles) const {
    int o = 0;
    Eigen::Matrix3d Wp = Wp0;
    if (!axis.isZero()) Wp = Wp0 * Eigen::AngleAxisd(v[o++], axis).toRotationMatrix();
    Eigen::Vector3d a = Eigen::Vector3d::Zero();
    for (int k = 0; k < model->DofCount(i); ++k) a[k] = v[o + k];
    if (angles) *angles = a;
    return Wp * F * RotationFromAngles(model->axes(i), a);
  }

  Eigen::VectorXd Residual(const Eigen::VectorXd& v) const {
    Eigen::Vector3d a;
    const Eigen::Matrix3d R = Placement(v, &a);
    Eigen::VectorXd r(3 + 9 + 3);
    r.head<3>() = std::sqrt(wdir) * (R.col(2) - W.col(2));
    for (int k = 0; k < 9; ++k) r[3 + k] = R(k / 3, k % 3) - W(k / 3, k % 3);
    for (int k = 0; k < 3; ++k) {
      double viol = 0;
      if (limits && k < model->DofCount(i)) {
        const JointLimit& l = model->joint(i).limits[k];
        viol = a[k] < l.min ? a[k] - l.min : (a[k] > l.max ? a[k] - l.max : 0.0);
      }
      r[12 + k] = std::sqrt(kLimitWeight) * viol;
    }
    return r;
  }

  // Levenberg-Marquardt with a numeric Jacobian; few parameters, smooth residual.
  Eigen::VectorXd Solve(Eigen::VectorXd v, double* cost) const {
    double lambda = 1e-3;
    Eigen::VectorXd r = Residual(v);
    double c = r.squaredNorm();
    for (int it = 0; it < 60 && c > 1e-24; ++it) {
      const int n = int(v.size());
      Eigen::MatrixXd J(r.size(), n);
      for (int k = 0; k < n; ++k) {
        Eigen::VectorXd vp = v;
        vp[k] += 1e-7;
        J.col(k) = (Residual(vp) - r) / 1e-7;
      }
      const Eigen::MatrixXd H = J.transpose() * J;
      const Eigen::VectorXd g = J.transpose() * r;
      bool improved = false;
      for (int tries = 0; tries < 10; ++tries) {
        Eigen::MatrixXd A = H;
        A.diagonal().array() *= (1.0 + lambda);
        A.diagonal().array() += 1e-12;
        const Eigen::VectorXd step = -A.ldlt().solve(g);
        const Eigen::VectorXd vn = v + step;
        const Eigen::VectorXd rn = Residual(vn);
        const double cn = rn.squaredNorm();
        if (cn < c) {
          v = vn;
          r = rn;
          const bool small = step.norm() < 1e-12 || c - cn < 1e-16 * c;
          c = cn;
          lambda = std::max(1e-9, lambda * 0.3);
          improved = true;
          if (small) it = 1000;
          break;
        }
        lambda *= 10;
      }
      if (!improved) break;
    }
    *cost = c;
    return v;
  }
};

// The two hinge angles that give the estimated bone direction the right angle to the twist axis,
// and the twist that then turns the bone onto it (closed form; seeds for the solver).
std::vector<Eigen::VectorXd> HingeSeeds(const ShiftProblem& P) {
  std::vector<Eigen::VectorXd> out;
  if (P.axis.isZero() || P.model->DofCount(P.i) != 1) return out;
  const int h = AxisIndex(P.model->axes(P.i)[0]);
  if (h == 2) return out;
  const Eigen::Vector3d dp = P.Wp0.transpose() * P.W.col(2);  // target direction, parent frame
  const Eigen::Vector3d b = P.F.transpose() * P.axis;         // twist axis, child's fixed frame
  const Eigen::Vector3d hz = Eigen::Vector3d::Unit(h).cross(Eigen::Vector3d::UnitZ());
  const double A = b.z(), B = b.dot(hz), rho = std::hypot(A, B);
  if (rho < 1e-9) return out;
  const double psi = std::atan2(B, A);
  const double acs = std::acos(std::clamp(P.axis.dot(dp) / rho, -1.0, 1.0));
  for (double th : {psi + acs, psi - acs}) {
    th = WrapAngle(th);
    const Eigen::Vector3d u = P.F * RotationFromAngles(P.model->axes(P.i), Eigen::Vector3d(th, 0, 0)).col(2);
    const Eigen::Vector3d up = u - u.dot(P.axis) * P.axis, dq = dp - dp.dot(P.axis) * P.axis;
    const double phi = std::atan2(P.axis.dot(up.cross(dq)), up.dot(dq));
    Eigen::VectorXd v(2);
    v << phi, th;
    out.push_back(v);
  }
  return out;
}

}  // namespace

BodyPose ShiftDofsToParents(const KinematicModel& model, const Eigen::Vector3d& root_position,
                            const std::vector<Eigen::Matrix3d>& world_R, const DofShiftOptions& options,
                            DofShiftReport* report) {
  const std::string problem = options.Check();
  if (!problem.empty()) throw InputError("DOF shifting options: " + problem);
  const int n = model.JointCount();
  if (int(world_R.size()) != n)
    throw InputError("DOF shifting: " + std::to_string(world_R.size()) + " rotations for a model of " +
                     std::to_string(n) + " joints.");
  DofShiftReport rep;
  BodyPose pose = NeutralPose(model);
  pose.root_position = root_position;
  std::vector<Eigen::Matrix3d> achieved(n);
  auto clamp_joint = [&](int j) {
    if (!options.enforce_limits) return;
    for (int k = 0; k < model.DofCount(j); ++k) {
      const JointLimit& l = model.joint(j).limits[k];
      const double c = std::clamp(pose.angles[j][k], l.min, l.max);
      // Round-off at a limit is not a clamp worth reporting.
      if (std::abs(c - pose.angles[j][k]) > 1e-9) ++rep.clamped_angles;
      pose.angles[j][k] = c;
    }
  };
  auto parent_world = [&](int j) -> Eigen::Matrix3d {
    return j == 0 ? Eigen::Matrix3d::Identity() : Eigen::Matrix3d(achieved[model.parent(j)]);
  };
  // A joint whose only child shifts its surplus into it is clamped after the shift, not before:
  // its estimate still holds the twist that belongs to the child.
  auto shifts = [&](int i) {
    const int p = model.parent(i);
    return model.DofCount(i) < 3 && p > 0 && model.DofCount(p) == 3 && model.children(p).size() == 1 &&
           model.parent_from_fixed(i).translation().norm() > 1e-6;
  };
  std::vector<bool> receives(n, false);
  for (int i = 1; i < n; ++i)
    if (shifts(i)) receives[model.parent(i)] = true;
  for (int i = 0; i < n; ++i) {
    const int p = model.parent(i);
    const Eigen::Matrix3d F = model.parent_from_fixed(i).linear();
    const Eigen::Matrix3d Wp = parent_world(i);
    const Eigen::Vector3d offset = model.parent_from_fixed(i).translation();
    const bool shift = shifts(i);
    if (!shift) {
      pose.angles[i] = AnglesFromRotation(model.axes(i), (Wp * F).transpose() * world_R[i]);
      if (model.DofCount(i) < 3 && i > 0) {
        // Refine within the limits with the same cost as a shifted joint (no twist available).
        ShiftProblem P{&model, i, Wp, Eigen::Vector3d::Zero(), F, world_R[i], options.direction_weight,
                       options.enforce_limits};
        Eigen::VectorXd v(model.DofCount(i));
        for (int k = 0; k < model.DofCount(i); ++k) v[k] = pose.angles[i][k];
        double cost = 0;
        v = P.Solve(v, &cost);
        for (int k = 0; k < model.DofCount(i); ++k) pose.angles[i][k] = v[k];
      }
      if (!receives[i]) clamp_joint(i);
      achieved[i] = Wp * F * RotationFromAngles(model.axes(i), pose.angles[i]);
      continue;
    }
    // Shift the surplus to the parent's twist about its bone axis.
    ShiftProblem P{&model, i, Wp, offset.normalized(), F, world_R[i], options.direction_weight,
                   options.enforce_limits};
    std::vector<Eigen::VectorXd> seeds = HingeSeeds(P);
    {
      Eigen::VectorXd v = Eigen::VectorXd::Zero(P.Params());
      const Eigen::Vector3d a = AnglesFromRotation(model.axes(i), (Wp * F).transpose() * world_R[i]);
      for (int k = 0; k < model.DofCount(i); ++k) v[1 + k] = a[k];
      seeds.push_back(v);
    }
    double best_cost = 1e300;
    Eigen::VectorXd best;
    for (const Eigen::VectorXd& s : seeds) {
      double cost = 0;
      const Eigen::VectorXd v = P.Solve(s, &cost);
      if (cost < best_cost) {
        best_cost = cost;
        best = v;
      }
    }
    // Apply the twist to the parent (its only child is i, so nothing else moves), keep it within its
    // limits, then fit i's own angles from the parent's final placement.
    const Eigen::Matrix3d parent_local = RotationFromAngles(model.axes(p), pose.angles[p]);
    pose.angles[p] = AnglesFromRotation(model.axes(p), parent_local * Eigen::AngleAxisd(best[0], P.axis).toRotationMatrix());
    clamp_joint(p);
    achieved[p] = parent_world(p) * model.parent_from_fixed(p).linear() * RotationFromAngles(model.axes(p), pose.angles[p]);
    ShiftProblem Q{&model, i, achieved[p], Eigen::Vector3d::Zero(), F, world_R[i], options.direction_weight,
                   options.enforce_limits};
    Eigen::VectorXd v = best.tail(model.DofCount(i));
    double cost = 0;
    v = Q.Solve(v, &cost);
    for (int k = 0; k < model.DofCount(i); ++k) pose.angles[i][k] = v[k];
    clamp_joint(i);
    achieved[i] = achieved[p] * F * RotationFromAngles(model.axes(i), pose.angles[i]);
    if (std::abs(best[0]) > 1e-9) ++rep.shifted_joints;
  }
  for (int i = 0; i < n; ++i) {
    const double change = std::acos(std::clamp(achieved[i].col(2).dot(world_R[i].col(2)), -1.0, 1.0));
    if (change > rep.max_direction_change) {
      rep.max_direction_change = change;
      rep.worst_joint = model.name(i);
    }
  }
  if (report) *report = rep;
  return pose;
}

}  // namespace hullcap
