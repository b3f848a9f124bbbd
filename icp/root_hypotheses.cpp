// The root's hypotheses: where the root (lower torso) may be, each start given a short 6-DOF ICP to
// rank it, the distinct placements in ranked order, and the few carried through the hierarchy.
#include "icp/internal/frame_fit.h"

#include "skeleton/forward_kinematics.h"
#include "skeleton/joint_rotation.h"

#include <algorithm>
#include <cmath>

namespace hullcap {
namespace fit_internal {

// The trunk: the root and the chain of joints above it (lower torso, abdomen, chest), rigid in the
// neutral pose. A pelvis alone is a short, round piece that slides along thighs merged with it (a
// squat); the trunk's length and its chest fix where the pelvis sits and which way it faces.
std::vector<int> TrunkJoints(const IcpModel& model, int segments) {
  const KinematicModel& km = model.kinematics();
  const std::vector<Eigen::Isometry3d>& neutral_world = model.neutral_world_from_joint();
  std::vector<int> trunk = {0};
  for (int j = 0; int(trunk.size()) <= segments;) {
    int up_child = -1;
    double best_up = 0;
    for (int c : km.children(j)) {
      const double u = (neutral_world[c].translation() - neutral_world[j].translation()).dot(model.up());
      if (u > best_up) best_up = u, up_child = c;
    }
    if (up_child < 0) break;
    trunk.push_back(up_child);
    j = up_child;
  }
  return trunk;
}

// Every start gets a short root ICP to rank it (the ranking schedule: root's, with fewer iterations,
// samples and data points); the hypotheses carried on are then fitted fully.
RootRanker::RootRanker(const FrameContext& ctx, const std::vector<int>& trunk)
    : ctx_(ctx), trunk_(trunk), ranking_(ctx.options.root), free_view_(ctx.View(nullptr)) {
  const FrameFitOptions& o = ctx.options;
  ranking_.max_iterations = std::min(ranking_.max_iterations, o.root_ranking_iterations);
  ranking_.max_samples = std::min(ranking_.max_samples, o.root_search.ranking_max_samples);
  ranking_.max_data_points = std::min(ranking_.max_data_points, o.root_search.ranking_max_data_points);
  root_from_world_neutral_ = ctx.model.neutral_world_from_joint()[0].inverse(Eigen::Isometry);
}

// A pelvis looks much the same from the front and the back; what tells them apart is the rest of
// the body (feet point forward, the face and chest differ from the back). So a root fit is ranked
// by its own inlier ratio plus that of the whole template hanging from it in the neutral pose.
double RootRanker::BodyScore(const Eigen::Isometry3d& world_from_root) const {
  const IcpModel& model = ctx_.model;
  const FrameFitOptions& o = ctx_.options;
  const std::vector<Eigen::Isometry3d>& neutral_world = model.neutral_world_from_joint();
  const Eigen::Isometry3d motion = world_from_root * root_from_world_neutral_;
  double sum = 0;
  int count = 0;
  for (int j = 1; j < model.kinematics().JointCount(); ++j) {
    const SegmentSurface& seg = model.segment(j);
    const double w = double(seg.samples.size());
    sum += w * QuickScore(seg, motion * neutral_world[j], free_view_, o.coarse_gate * o.root_search.body_gate_scale,
                          o.root_search.body_normal_min_dot, o.quick_score_samples);
    count += int(seg.samples.size());
  }
  return count ? sum / count : 0.0;
}

Hypothesis RootRanker::FitRoot(const Hypothesis& s, const IcpSchedule& schedule) const {
  const IcpBody body = Single(ctx_.model.segment(0), s.world_from_root);
  const BodyFitResult r = FitBody(body, IcpMotion::kFree, Eigen::Vector3d::Zero(), free_view_, schedule);
  Hypothesis h = s;
  h.world_from_root = r.delta * s.world_from_root;
  h.score = r.inlier_ratio + BodyScore(h.world_from_root) - r.rms;  // rms in metres: a tie-breaker
  return h;
}

// The trunk fitted rigidly from s (only its motion is used), then the root alone from there (the
// spine need not be straight), ranked as FitRoot.
Hypothesis RootRanker::FitByTrunk(const Hypothesis& s) const {
  if (trunk_.size() < 2) return FitRoot(s, ranking_);
  const std::vector<Eigen::Isometry3d>& neutral_world = ctx_.model.neutral_world_from_joint();
  IcpBody body;
  const Eigen::Isometry3d motion = s.world_from_root * root_from_world_neutral_;
  for (int j : trunk_) {
    body.parts.push_back(&ctx_.model.segment(j));
    body.world_from_part.push_back(motion * neutral_world[j]);
  }
  IcpSchedule trunk_schedule = ranking_;
  trunk_schedule.evaluate = false;  // only its motion is used: the root is fitted and ranked next
  const BodyFitResult r = FitBody(body, IcpMotion::kFree, Eigen::Vector3d::Zero(), free_view_, trunk_schedule);
  Hypothesis trunk_fit = s;
  trunk_fit.world_from_root = r.delta * s.world_from_root;
  return FitRoot(trunk_fit, ranking_);
}

// Both ways from every start: the rigid trunk can miss when the spine is bent far, the root alone
// when it is merged with the thighs; the ranking picks between them.
void RootRanker::Rank(const Hypothesis& s, std::vector<Hypothesis>* out) const {
  out->push_back(FitRoot(s, ranking_));
  if (trunk_.size() > 1) out->push_back(FitByTrunk(s));
}

// Root starts: the start pose's root, then the template moved onto the data's centroid and turned
// about the vertical through the root to root_yaw_candidates orientations.
std::vector<Hypothesis> RootStarts(const FrameContext& ctx, const std::vector<Eigen::Vector3f>& points) {
  const IcpModel& model = ctx.model;
  const KinematicModel& km = model.kinematics();
  const FrameFitOptions& o = ctx.options;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3f& p : points) centroid += p.cast<double>();
  centroid /= double(points.size());
  const Eigen::Isometry3d root_neutral = km.world_from_fixed_neutral(0);
  const Eigen::Vector3d root_at = root_neutral.translation() + (centroid - model.neutral_centroid());
  std::vector<Hypothesis> starts;
  if (ctx.start) {
    Hypothesis h;
    h.world_from_root = ForwardKinematics(km, *ctx.start)[0];
    h.from_start = true;
    starts.push_back(h);
  }
  for (int k = 0; k < o.root_yaw_candidates; ++k) {
    Hypothesis h;
    const double yaw = 2 * kPi * k / o.root_yaw_candidates;
    h.world_from_root.linear() = Eigen::AngleAxisd(yaw, model.up()).toRotationMatrix() * root_neutral.linear();
    h.world_from_root.translation() = root_at;
    starts.push_back(h);
  }
  return starts;
}

// The ranked root fits best first, those that are the same placement as a better one dropped; the
// start pose's hypothesis leads when it fits about as well as the best (tracking: prefer the
// previous frame's root unless another start is clearly better).
std::vector<Hypothesis> DistinctHypotheses(const std::vector<Hypothesis>& fitted, bool have_start,
                                           const RootSearchOptions& o) {
  std::vector<int> order(fitted.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = int(i);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return fitted[a].score > fitted[b].score; });
  std::vector<Hypothesis> distinct;
  for (int i : order) {
    bool dup = false;
    for (Hypothesis& d : distinct) {
      if (!SameHypothesis(d.world_from_root, fitted[i].world_from_root, o)) continue;
      dup = true;
      d.from_start = d.from_start || fitted[i].from_start;  // the same root as the start pose's
    }
    if (!dup) distinct.push_back(fitted[i]);
  }
  if (have_start && !distinct.empty() && !distinct[0].from_start) {
    for (std::size_t i = 1; i < distinct.size(); ++i)
      if (distinct[i].from_start && distinct[i].score > distinct[0].score - o.start_pose_margin)
        std::swap(distinct[0], distinct[i]);
  }
  return distinct;
}

// The hypotheses carried on: the best, then preferably ones turned more than turned_yaw_degrees
// from those already chosen (a body seen from behind looks much like one seen from the front).
// Marks them in *used (sized to distinct).
std::vector<int> ChooseHypotheses(const std::vector<Hypothesis>& distinct, const FrameFitOptions& o,
                                  std::vector<bool>* used) {
  const double turned = Radians(o.root_search.turned_yaw_degrees);
  auto yaw_of = [&](const Hypothesis& h) {
    const Eigen::Vector3d x = h.world_from_root.linear().col(0);
    return std::atan2(x.y(), x.x());
  };
  std::vector<int> chosen;
  used->assign(distinct.size(), false);
  while (int(chosen.size()) < o.root_hypotheses && chosen.size() < distinct.size()) {
    int pick = -1;
    for (std::size_t i = 0; i < distinct.size() && pick < 0; ++i) {
      if ((*used)[i]) continue;
      bool far = true;
      for (int c : chosen) far = far && std::abs(WrapAngle(yaw_of(distinct[i]) - yaw_of(distinct[c]))) > turned;
      if (far) pick = int(i);
    }
    for (std::size_t i = 0; i < distinct.size() && pick < 0; ++i)
      if (!(*used)[i]) pick = int(i);
    (*used)[pick] = true;
    chosen.push_back(pick);
  }
  return chosen;
}

// The pelvis may be far from where a standing template puts it (a deep squat lowers it, pushes it
// back and tips it forward): the best `wide_bases` hypotheses again from lower, further back and
// pitched-forward starts (RecoveryOptions), each ranked both ways like the first starts. Best first.
std::vector<Hypothesis> WideRootStarts(const FrameContext& ctx, const RootRanker& ranker,
                                       const std::vector<Hypothesis>& distinct) {
  const IcpModel& model = ctx.model;
  const RecoveryOptions& o = ctx.options.recovery;
  std::vector<Hypothesis> wide;
  int bases = 0;
  for (std::size_t i = 0; i < distinct.size() && bases < o.wide_bases; ++i, ++bases) {
    const Hypothesis& b = distinct[i];
    const Eigen::Matrix3d R = b.world_from_root.linear();
    Eigen::Vector3d back = -R.col(0);
    back -= back.dot(model.up()) * model.up();
    if (back.norm() > 1e-6) back.normalize();
    for (double down : o.wide_drops)
      for (double behind : o.wide_backs)
        for (double pitch_deg : o.wide_pitches_degrees) {
          Hypothesis h = b;
          h.world_from_root.linear() = R * AxisRotation(1, pitch_deg * kPi / 180);
          h.world_from_root.translation() = b.world_from_root.translation() - down * model.up() + behind * back;
          ranker.Rank(h, &wide);
        }
  }
  std::stable_sort(wide.begin(), wide.end(), [](const Hypothesis& a, const Hypothesis& b) { return a.score > b.score; });
  return wide;
}

bool SameHypothesis(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, const RootSearchOptions& o) {
  return (a.translation() - b.translation()).norm() < o.same_distance &&
         Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle() < Radians(o.same_angle_degrees);
}

}  // namespace fit_internal
}  // namespace hullcap
