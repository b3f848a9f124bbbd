#include "icp/functional/functional_joints.h"

#include "icp/point_tree.h"
#include "icp/segment_icp.h"
#include "common/input_error.h"
#include "skeleton/humanoid.h"

#include <Eigen/Eigenvalues>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace hullcap {

namespace {

using V3 = Eigen::Vector3d;
using J = HumanoidJoint;
constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

// The joints a trial moves enough to measure: shoulders, elbows, wrists, hips, knees, ankles.
constexpr J kRefined[] = {J::kLeftArm,   J::kLeftForeArm,  J::kLeftHand,  J::kRightArm, J::kRightForeArm,
                          J::kRightHand, J::kLeftUpLeg,    J::kLeftLeg,   J::kLeftFoot, J::kRightUpLeg,
                          J::kRightLeg,  J::kRightFoot};

// Per frame: each segment's world motion from the scan pose, when its free fit was usable.
struct FrameMotions {
  bool fitted = false;
  double inlier_ratio = 0;
  std::vector<Eigen::Isometry3d> motion;  // world_from_scan per segment
  std::vector<std::uint8_t> usable;
};

FrameMotions MeasureFrame(const IcpModel& model, const TrialFrame& frame, const FunctionalJointOptions& o) {
  FrameMotions out;
  const KinematicModel& km = model.kinematics();
  const int n = km.JointCount();
  const FrameFit fit = FitFrame(model, frame.points, frame.normals, o.fit);
  out.inlier_ratio = fit.inlier_ratio;
  // A poor fit (flagged) still places most segments: each segment's own free fit below decides
  // whether it is used in this frame.
  if (fit.status == FitStatus::kFailed) return out;
  out.fitted = true;
  // Data: the hull's points thinned to 1 cm.
  std::vector<Eigen::Vector3f> pts, nrm;
  for (int i : SubsampleBySpacing(frame.points, 0.01)) pts.push_back(frame.points[std::size_t(i)]), nrm.push_back(frame.normals[std::size_t(i)]);
  const PointTree data_tree(pts);
  // Labels: each data point belongs to the segment of the nearest posed template point.
  std::vector<Eigen::Vector3f> posed;
  std::vector<int> owner;
  for (int s = 0; s < n; ++s) {
    const SegmentSurface& seg = model.segment(s);
    const Eigen::Isometry3f w = fit.world_from_joint[std::size_t(s)].cast<float>();
    for (int i : seg.samples) posed.push_back(w * seg.points[std::size_t(i)]), owner.push_back(s);
  }
  const PointTree posed_tree(posed);
  std::vector<int> label(pts.size(), -1);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    float d2 = 0;
    const int k = posed_tree.Nearest(pts[i], float(o.label_distance), &d2);
    if (k >= 0) label[i] = owner[std::size_t(k)];
  }
  out.motion.assign(std::size_t(n), Eigen::Isometry3d::Identity());
  out.usable.assign(std::size_t(n), 0);
  std::vector<std::uint8_t> excluded(pts.size());
  for (int s = 0; s < n; ++s) {
    for (std::size_t i = 0; i < pts.size(); ++i) excluded[i] = label[i] == s ? 0 : 1;
    FrameDataView view;
    view.points = &pts;
    view.normals = &nrm;
    view.tree = &data_tree;
    view.claimed = excluded.data();
    IcpBody body;
    body.parts = {&model.segment(s)};
    body.world_from_part = {fit.world_from_joint[std::size_t(s)]};
    const BodyFitResult r = FitBody(body, IcpMotion::kFree, V3::Zero(), view, o.segment);
    if (r.inlier_ratio < o.min_segment_inliers) continue;
    out.usable[std::size_t(s)] = 1;
    out.motion[std::size_t(s)] = r.delta * fit.world_from_joint[std::size_t(s)] * km.world_from_fixed_neutral(s).inverse();
  }
  return out;
}

double ResidualRms(const std::vector<Eigen::Matrix3d>& D, const std::vector<V3>& e, const std::vector<int>& use,
                   const V3& c) {
  double sum = 0;
  for (int t : use) sum += (D[std::size_t(t)] * c + e[std::size_t(t)]).squaredNorm();
  return use.empty() ? 0.0 : std::sqrt(sum / double(use.size()));
}

// Least squares for c with undetermined directions held at c0; returns the count of determined ones.
// A direction is determined when the trial's information along it is at least `share` of the largest
// and the solution's standard error along it (the residual's spread over the square root of that
// information) is at most `max_se` metres: a noisy trial that turns a joint little in some direction
// would otherwise move the centre there by its noise.
int SolveCentre(const std::vector<Eigen::Matrix3d>& D, const std::vector<V3>& e, const std::vector<int>& use,
                const V3& c0, double share, double max_se, V3* c) {
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  V3 g = V3::Zero();
  for (int t : use) {
    A += D[std::size_t(t)].transpose() * D[std::size_t(t)];
    g -= D[std::size_t(t)].transpose() * e[std::size_t(t)];
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(A);
  const double top = std::max(1e-12, eig.eigenvalues().maxCoeff());
  bool keep[3];
  for (int k = 0; k < 3; ++k) keep[k] = eig.eigenvalues()(k) > share * top;
  auto solve = [&] {
    V3 x = V3::Zero();
    for (int k = 0; k < 3; ++k) {
      const V3 v = eig.eigenvectors().col(k);
      x += keep[k] ? V3(v * (v.dot(g) / eig.eigenvalues()(k))) : V3(v * v.dot(c0));
    }
    return x;
  };
  *c = solve();
  int determined = int(keep[0]) + int(keep[1]) + int(keep[2]);
  if (determined == 0) return 0;
  double sum = 0;
  for (int t : use) sum += (D[std::size_t(t)] * *c + e[std::size_t(t)]).squaredNorm();
  const double sigma = std::sqrt(sum / std::max(1.0, 3.0 * double(use.size()) - double(determined)));
  bool dropped = false;
  for (int k = 0; k < 3; ++k)
    if (keep[k] && sigma / std::sqrt(eig.eigenvalues()(k)) > max_se) keep[k] = false, dropped = true;
  if (!dropped) return determined;
  *c = solve();
  return int(keep[0]) + int(keep[1]) + int(keep[2]);
}

std::string Cm(double m) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f cm", 100 * m);
  return b;
}

}  // namespace

std::string FunctionalJointOptions::Check() const {
  if (std::string p = fit.Check(); !p.empty()) return "fit: " + p;
  if (std::string p = segment.Check(); !p.empty()) return "segment: " + p;
  if (!(label_distance > 0)) return "label_distance must be positive.";
  if (!(min_range_deg >= 0 && min_range_deg < 180)) return "min_range_deg must be in [0, 180).";
  if (!(determined_share > 0 && determined_share < 1)) return "determined_share must be in (0, 1).";
  if (!(max_standard_error > 0)) return "max_standard_error must be positive.";
  if (!(max_move > 0)) return "max_move must be positive.";
  if (!(min_segment_inliers >= 0 && min_segment_inliers <= 1)) return "min_segment_inliers must be in [0, 1].";
  if (min_frames < 2) return "min_frames must be at least 2.";
  return "";
}

std::string FunctionalJointResult::Summary() const {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(1);
  s << "functional joint centres from " << frames_fitted << " of " << frames_total << " trial frames fitted";
  s.precision(3);
  s << "; fit inlier ratio " << inlier_before << " -> " << inlier_after << "\n";
  s.precision(1);
  for (const FunctionalJoint& j : joints) {
    s << "  " << j.name << ": ";
    if (j.moved)
      s << "moved " << 100 * j.distance << " cm (" << j.determined_axes << " of 3 directions), rotation about it "
        << 100 * j.rms_before << " -> " << 100 * j.rms_after << " cm rms over " << j.frames << " frames, range "
        << j.range_deg << " deg";
    else
      s << "kept: " << j.note;
    s << "\n";
  }
  const int limbs[] = {int(J::kLeftArm), int(J::kLeftForeArm), int(J::kRightArm), int(J::kRightForeArm),
                       int(J::kLeftUpLeg), int(J::kLeftLeg), int(J::kRightUpLeg), int(J::kRightLeg)};
  s << "  bones:";
  for (int b : limbs)
    if (std::size_t(b) < bone_after.size())
      s << " " << HumanoidJointName(J(b)) << " " << 100 * bone_before[std::size_t(b)] << "->"
        << 100 * bone_after[std::size_t(b)];
  s << " cm\n";
  return s.str();
}

FunctionalJointResult RefineJointCentres(const BodyTemplate& seed, const std::vector<TrialFrame>& frames,
                                         const FunctionalJointOptions& o,
                                         const std::function<void(int, int)>& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  if (const std::string p = o.Check(); !p.empty()) throw InputError("functional joint options: " + p);
  if (const std::string p = seed.Check(); !p.empty()) throw InputError("functional joint centres: the template: " + p);
  const IcpModel model = IcpModel::Prepare(seed, o.model);
  const KinematicModel& km = model.kinematics();
  if (km.JointCount() != kHumanoidJointCount)
    throw InputError("functional joint centres: the template is not the standard 17-joint body.");
  FunctionalJointResult res;
  res.body_template = seed;
  res.frames_total = int(frames.size());
  std::vector<FrameMotions> m(frames.size());
  std::atomic<int> done{0};
  tbb::parallel_for(std::size_t(0), frames.size(), [&](std::size_t i) {
    m[i] = MeasureFrame(model, frames[i], o);
    const int d = ++done;
    if (progress) progress(d, 2 * int(frames.size()));
  });
  double inl = 0;
  for (const FrameMotions& f : m) {
    res.frames_fitted += f.fitted;
    inl += f.inlier_ratio;
  }
  res.inlier_before = frames.empty() ? 0.0 : inl / double(frames.size());

  HumanoidLandmarks lm = LandmarksOf(km, seed.forward, seed.up);

  bool any = false;
  for (J jj : kRefined) {
    const int j = int(jj), p = km.parent(j);
    FunctionalJoint fj;
    fj.joint = j;
    fj.name = km.name(j);
    fj.before = fj.after = km.joint(j).origin;
    std::vector<Eigen::Matrix3d> D(m.size());
    std::vector<V3> e(m.size());
    std::vector<int> use;
    Eigen::Quaterniond ref;
    bool have_ref = false;
    for (std::size_t t = 0; t < m.size(); ++t) {
      if (!m[t].fitted || !m[t].usable[std::size_t(p)] || !m[t].usable[std::size_t(j)]) continue;
      const Eigen::Isometry3d &P = m[t].motion[std::size_t(p)], &C = m[t].motion[std::size_t(j)];
      D[t] = P.linear() - C.linear();
      e[t] = P.translation() - C.translation();
      use.push_back(int(t));
      const Eigen::Quaterniond rel(P.linear().transpose() * C.linear());
      if (!have_ref) ref = rel, have_ref = true;
      fj.range_deg = std::max(fj.range_deg, ref.angularDistance(rel) * kRadToDeg);
    }
    fj.frames = int(use.size());
    fj.rms_before = ResidualRms(D, e, use, fj.before);
    if (fj.frames < o.min_frames) {
      fj.note = "only " + std::to_string(fj.frames) + " frames with both segments fitted (" +
                std::to_string(o.min_frames) + " needed)";
    } else if (fj.range_deg < o.min_range_deg) {
      char b[96];
      std::snprintf(b, sizeof b, "it turned only %.0f deg in the trial (%.0f needed)", fj.range_deg, o.min_range_deg);
      fj.note = b;
    } else {
      V3 c;
      fj.determined_axes = SolveCentre(D, e, use, fj.before, o.determined_share, o.max_standard_error, &c);
      // Once more without the frames the first solution explains worst (a segment's fit gone astray).
      std::vector<double> r;
      for (int t : use) r.push_back((D[std::size_t(t)] * c + e[std::size_t(t)]).norm());
      std::vector<double> sorted = r;
      std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
      const double limit = std::max(0.01, 3.0 * sorted[sorted.size() / 2]);
      std::vector<int> kept;
      for (std::size_t k = 0; k < use.size(); ++k)
        if (r[k] <= limit) kept.push_back(use[k]);
      if (int(kept.size()) >= o.min_frames) {
        use = kept;
        fj.determined_axes = SolveCentre(D, e, use, fj.before, o.determined_share, o.max_standard_error, &c);
        fj.frames = int(use.size());
        fj.rms_before = ResidualRms(D, e, use, fj.before);
      }
      // A hip's position across the body stays the scan's (measured from the pelvis in 3D): a trial's
      // leg swings are mostly forwards and back, which fix a hip centre only in the sagittal plane,
      // and in its abduction the inner thigh's hull merges with the other leg's and the pelvis's, so
      // the functional centre drifts, mostly outwards (0.5-2 cm across the body on the bodies this
      // was chosen on, where the scan's was nearer to the truth for three hips of four).
      if (o.hip_width_from_scan && (jj == J::kLeftUpLeg || jj == J::kRightUpLeg)) {
        const V3 across = seed.up.cross(seed.forward).normalized();
        c -= across * across.dot(c - fj.before);
        fj.determined_axes = std::min(fj.determined_axes, 2);
      }
      // A hinge (elbow, knee) turns about one axis, which says nothing of where along that axis its
      // centre is: what a trial shows there is the twist of the segments' fits, not the joint.
      if (o.hinge_axis_from_scan && km.DofCount(j) == 1) {
        const V3 axis = km.world_from_fixed_neutral(j).linear().col(km.axes(j)[0] - 'X');
        c -= axis * axis.dot(c - fj.before);
        fj.determined_axes = std::min(fj.determined_axes, 2);
      }
      fj.rms_after = ResidualRms(D, e, use, c);
      const double dist = (c - fj.before).norm();
      if (fj.determined_axes == 0) {
        fj.note = "the trial determined no direction of it";
      } else if (dist > o.max_move) {
        fj.note = "the trial would move it " + Cm(dist) + ", more than the " + Cm(o.max_move) + " trusted";
      } else {
        fj.moved = true;
        fj.after = c;
        fj.distance = dist;
        lm.joint_centre[std::size_t(j)] = c;
        any = true;
      }
    }
    res.joints.push_back(fj);
  }
  res.bone_before.resize(std::size_t(kHumanoidJointCount));
  for (int i = 0; i < kHumanoidJointCount; ++i) res.bone_before[std::size_t(i)] = km.bone_length(i);
  res.bone_after = res.bone_before;
  if (any) {
    lm.joint_centre[std::size_t(J::kHips)] =
        0.5 * (lm.joint_centre[std::size_t(J::kLeftUpLeg)] + lm.joint_centre[std::size_t(J::kRightUpLeg)]);
    res.body_template.model = HingeAxesAcrossTheBend(BuildHumanoidModel(lm));
    for (int i = 0; i < kHumanoidJointCount; ++i) res.bone_after[std::size_t(i)] = res.body_template.model.bone_length(i);
    std::string& notes = res.body_template.provenance.notes;
    notes += (notes.empty() ? "" : "; ") + std::string("joint centres refined functionally from ") +
             std::to_string(res.frames_fitted) + " trial frames";
    // The trial fitted again with the refined template: how much the fit improved.
    const IcpModel refined = IcpModel::Prepare(res.body_template, o.model);
    std::vector<double> after(frames.size(), 0.0);
    tbb::parallel_for(std::size_t(0), frames.size(), [&](std::size_t i) {
      after[i] = FitFrame(refined, frames[i].points, frames[i].normals, o.fit).inlier_ratio;
      const int d = ++done;
      if (progress) progress(d, 2 * int(frames.size()));
    });
    double sum = 0;
    for (double a : after) sum += a;
    res.inlier_after = frames.empty() ? 0.0 : sum / double(frames.size());
  } else {
    res.inlier_after = res.inlier_before;
    if (progress) progress(2 * int(frames.size()), 2 * int(frames.size()));
  }
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace hullcap
