#include "icp/hierarchical_icp.h"

#include "common/input_error.h"
#include "skeleton/forward_kinematics.h"
#include "skeleton/joint_rotation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

namespace hullcap {

namespace {

constexpr double kPi = 3.14159265358979323846;

struct Hypothesis {
  Eigen::Isometry3d world_from_root = Eigen::Isometry3d::Identity();
  double score = 0;
  bool from_start = false;
};

struct FrameContext {
  const IcpModel& model;
  const FrameFitOptions& options;
  const BodyPose* start;
  SparseData data;  // the frame's points thinned to options.data_spacing, with their tree
  FrameDataView View(const std::uint8_t* claimed) const {
    FrameDataView v;
    v.points = &data.points;
    v.normals = &data.normals;
    v.tree = &data.tree;
    v.claimed = claimed;
    v.sparse = nullptr;
    return v;
  }
  // Inlier gate against the thinned data: a model point may lie up to half a spacing from the
  // nearest kept data point even when it is on the surface.
  double InlierGate() const { return options.inlier_distance + 0.5 * options.data_spacing; }
};

double Score(const FrameFit& f) { return f.inlier_ratio + f.data_explained; }

IcpBody Single(const SegmentSurface& s, const Eigen::Isometry3d& w) {
  IcpBody b;
  b.parts = {&s};
  b.world_from_part = {w};
  return b;
}

// Share of the (thinned) data near the posed model: samples are spaced, so allow half a spacing.
// Each data point is tried against the segments whose bounding sphere reaches it, in the segment's
// own frame (its sample tree is built once), until one has a sample near it.
void ExplainData(const FrameContext& ctx, FrameFit* fit) {
  const int n = ctx.model.kinematics().JointCount();
  const float gate = float(ctx.options.inlier_distance + 0.5 * ctx.model.options().sample_spacing);
  std::vector<Eigen::Matrix3f> R(n);
  std::vector<Eigen::Vector3f> t(n), centre(n);
  std::vector<float> reach2(n);
  for (int j = 0; j < n; ++j) {
    const SegmentSurface& s = ctx.model.segment(j);
    R[j] = fit->world_from_joint[j].linear().cast<float>();
    t[j] = fit->world_from_joint[j].translation().cast<float>();
    centre[j] = R[j] * s.centre + t[j];
    reach2[j] = s.samples.empty() ? -1.0f : (s.radius + gate) * (s.radius + gate);
  }
  int explained = 0;
  for (const Eigen::Vector3f& p : ctx.data.points) {
    for (int j = 0; j < n; ++j) {
      if ((p - centre[j]).squaredNorm() >= reach2[j]) continue;
      float d2;
      if (ctx.model.segment(j).sample_tree.Nearest(R[j].transpose() * (p - t[j]), gate, &d2) >= 0) {
        ++explained;
        break;
      }
    }
  }
  fit->data_explained = ctx.data.points.empty() ? 0.0 : double(explained) / double(ctx.data.points.size());
}

// Final figures of a pose against all the data (no claims); the data explained only when asked
// (it is needed to compare hypotheses and for the answer, not to judge a first fit).
void Evaluate(const FrameContext& ctx, FrameFit* fit, bool explain) {
  const KinematicModel& km = ctx.model.kinematics();
  const FrameFitOptions& o = ctx.options;
  const FrameDataView all = ctx.View(nullptr);
  int samples = 0, inliers = 0;
  double sq = 0;
  for (int j = 0; j < km.JointCount(); ++j) {
    const SegmentSurface& s = ctx.model.segment(j);
    const BodyFitResult e = EvaluateBody(Single(s, fit->world_from_joint[j]), all, ctx.InlierGate(),
                                         o.segment.normal_min_dot);
    SegmentFitSummary& sum = fit->segments[j];
    sum.samples = e.samples;
    sum.inliers = e.inliers;
    sum.inlier_ratio = e.inlier_ratio;
    sum.rms = e.rms;
    samples += e.samples;
    inliers += e.inliers;
    sq += e.rms * e.rms * e.inliers;
  }
  fit->inlier_ratio = samples ? double(inliers) / samples : 0.0;
  fit->residual_rms = inliers ? std::sqrt(sq / inliers) : 0.0;
  if (explain) ExplainData(ctx, fit);
}

// Motion rotations to try for joint j, as a coarse grid over what its DOFs allow: the bone pointed
// along a Fibonacci sphere of directions (no twist), kept when the Euler angles are within the limits
// (5 degrees margin); a hinge also swept over its range, and all directions kept.
std::vector<Eigen::Matrix3d> CoarseRotations(const KinematicModel& km, int j, int directions) {
  std::vector<Eigen::Matrix3d> out;
  const double margin = 5 * kPi / 180;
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
    const double step = 15 * kPi / 180;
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

// Fraction of (about 40) samples with an unclaimed data point within `gate`, normals agreeing.
double QuickScore(const SegmentSurface& seg, const Eigen::Isometry3d& w, const FrameDataView& view, double gate,
                  double min_dot) {
  const Eigen::Matrix3f R = w.linear().cast<float>();
  const Eigen::Vector3f t = w.translation().cast<float>();
  const int stride = std::max<int>(1, int(seg.samples.size()) / 40);
  int n = 0, hit = 0;
  for (std::size_t i = 0; i < seg.samples.size(); i += stride) {
    const int k = seg.samples[i];
    ++n;
    float d2;
    const int d = view.tree->Nearest(R * seg.points[k] + t, float(gate), &d2, view.claimed);
    if (d >= 0 && (R * seg.normals[k]).dot((*view.normals)[d]) >= min_dot) ++hit;
  }
  return n ? double(hit) / n : 0.0;
}

// Joint j's coarse grid (CoarseRotations), each rotation scored by QuickScore with the segment placed
// at `neutral` turned by it, best first.
std::vector<std::pair<double, Eigen::Matrix3d>> RankedGrid(const FrameContext& ctx, int j,
                                                           const Eigen::Isometry3d& neutral,
                                                           const FrameDataView& view) {
  const FrameFitOptions& o = ctx.options;
  const SegmentSurface& seg = ctx.model.segment(j);
  std::vector<std::pair<double, Eigen::Matrix3d>> grid;
  for (const Eigen::Matrix3d& R : CoarseRotations(ctx.model.kinematics(), j, o.coarse_directions)) {
    Eigen::Isometry3d w = neutral;
    w.linear() = neutral.linear() * R;
    grid.emplace_back(QuickScore(seg, w, view, o.coarse_gate, o.segment.normal_min_dot), R);
  }
  std::stable_sort(grid.begin(), grid.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  return grid;
}

// A start worth trying: at least 20 degrees from every start tried.
bool FarFromAll(const Eigen::Matrix3d& R, const std::vector<Eigen::Matrix3d>& tried) {
  for (const Eigen::Matrix3d& t : tried)
    if (RotationAngleBetween(t, R) < 20 * kPi / 180) return false;
  return true;
}

// Fits one segment about its joint centre from several starts; returns the chosen world placement.
// Starts: the start pose's rotation (if given), the neutral one, and the best few of a coarse grid
// scored by QuickScore; more of the grid when the best fit is still poor.
Eigen::Isometry3d FitChild(const FrameContext& ctx, int j, const Eigen::Isometry3d& parent_world,
                           const std::vector<std::uint8_t>& claimed, SegmentFitSummary* summary) {
  const KinematicModel& km = ctx.model.kinematics();
  const FrameFitOptions& o = ctx.options;
  const SegmentSurface& seg = ctx.model.segment(j);
  const Eigen::Isometry3d neutral = parent_world * km.parent_from_fixed(j);
  const Eigen::Vector3d c = neutral.translation();
  const FrameDataView view = ctx.View(claimed.data());
  auto placed = [&](const Eigen::Matrix3d& local) {
    Eigen::Isometry3d w = neutral;
    w.linear() = neutral.linear() * local;
    return w;
  };

  std::vector<Eigen::Matrix3d> starts;
  if (ctx.start) starts.push_back(MotionRotation(km, *ctx.start, j));
  starts.push_back(Eigen::Matrix3d::Identity());
  // Coarse grid, best first.
  std::vector<std::pair<double, Eigen::Matrix3d>> grid;
  bool grid_scored = false;
  auto score_grid = [&] {
    if (grid_scored) return;
    grid_scored = true;
    grid = RankedGrid(ctx, j, neutral, view);
  };
  std::size_t next = 0;
  auto take_grid = [&](int count, std::vector<Eigen::Matrix3d>* have, std::vector<Eigen::Matrix3d>* out) {
    if (count > 0) score_grid();
    for (; next < grid.size() && count > 0; ++next) {
      if (!FarFromAll(grid[next].second, *have)) continue;
      have->push_back(grid[next].second);
      out->push_back(grid[next].second);
      --count;
    }
  };
  std::vector<Eigen::Matrix3d> tried = starts;

  Eigen::Isometry3d best_w = neutral;
  BodyFitResult best;
  best.inlier_ratio = -1;
  auto attempt = [&](const Eigen::Matrix3d& local) {
    const Eigen::Isometry3d w0 = placed(local);
    const BodyFitResult r = FitBody(Single(seg, w0), IcpMotion::kRotationAboutPivot, c, view, o.segment);
    const bool better = r.inlier_ratio > best.inlier_ratio + 1e-9 ||
                        (std::abs(r.inlier_ratio - best.inlier_ratio) <= 1e-9 && r.rms < best.rms);
    if (better) {
      best = r;
      best_w = r.delta * w0;
    }
  };
  for (const Eigen::Matrix3d& R : starts) attempt(R);
  // The coarse grid only when the plain start did not fit well (most segments of most frames do).
  if (best.inlier_ratio < o.coarse_accept_ratio) {
    std::vector<Eigen::Matrix3d> coarse;
    take_grid(o.coarse_starts, &tried, &coarse);
    for (const Eigen::Matrix3d& R : coarse) attempt(R);
  }
  int retries = 0;
  if (best.inlier_ratio < o.segment_retry_ratio) {
    std::vector<Eigen::Matrix3d> more;
    take_grid(3, &tried, &more);
    for (const Eigen::Matrix3d& R : more) {
      attempt(R);
      ++retries;
    }
  }
  summary->iterations = best.iterations;
  summary->converged = best.converged;
  summary->retries = retries;
  return best_w;
}

// The hierarchy over joints [begin, end) (parents before children, every parent already placed in
// *est): each fitted by FitChild against the data not yet claimed, then claiming what it explains.
void FitInOrder(const FrameContext& ctx, std::vector<int>::const_iterator begin, std::vector<int>::const_iterator end,
                std::vector<Eigen::Isometry3d>* est, std::vector<std::uint8_t>* claimed,
                std::vector<SegmentFitSummary>* summaries) {
  const KinematicModel& km = ctx.model.kinematics();
  const FrameFitOptions& o = ctx.options;
  for (auto it = begin; it != end; ++it) {
    const int j = *it;
    (*summaries)[j] = SegmentFitSummary{};
    (*est)[j] = FitChild(ctx, j, (*est)[km.parent(j)], *claimed, &(*summaries)[j]);
    ClaimExplainedPoints(Single(ctx.model.segment(j), (*est)[j]), ctx.View(claimed->data()), o.claim_distance,
                         o.claim_normal_dot, claimed);
  }
}

// The segments of joint r's subtree (r first, parents before children).
std::vector<int> Subtree(const KinematicModel& km, int r) {
  std::vector<int> out = {r};
  for (std::size_t i = 0; i < out.size(); ++i)
    for (int c : km.children(out[i])) out.push_back(c);
  return out;
}

// Samples of the subtree's segments with an inlier within the gate, against the data `view` leaves.
int SubtreeInliers(const FrameContext& ctx, const std::vector<int>& subtree, const std::vector<Eigen::Isometry3d>& w,
                   const FrameDataView& view) {
  int inliers = 0;
  for (int j : subtree)
    inliers += EvaluateBody(Single(ctx.model.segment(j), w[j]), view, ctx.InlierGate(),
                            ctx.options.segment.normal_min_dot).inliers;
  return inliers;
}

// Recovery aimed at what failed: each chain hanging from the trunk (an arm, a leg, the neck and
// head) with a segment matching below accept_segment_ratio is fitted again, its first joint from the
// best `limb_recovery_starts` rotations of the coarse grid and its other joints by the hierarchy from
// there, against the data the rest of the body leaves; the chain keeps whichever placement matches
// more of its samples. The rest of the body stays where the fit put it. Returns the chains refitted.
int RefitPoorLimbs(const FrameContext& ctx, const std::vector<bool>& in_trunk, const FrameFit& fit,
                   std::vector<Eigen::Isometry3d>* est, std::vector<SegmentFitSummary>* summaries) {
  const KinematicModel& km = ctx.model.kinematics();
  const FrameFitOptions& o = ctx.options;
  const int n = km.JointCount();
  std::vector<int> roots;
  for (int j = 0; j < n; ++j) {
    if (in_trunk[j] || fit.segments[j].samples == 0 || fit.segments[j].inlier_ratio >= o.accept_segment_ratio) continue;
    int r = j;
    while (km.parent(r) >= 0 && !in_trunk[km.parent(r)]) r = km.parent(r);
    if (km.parent(r) >= 0 && std::find(roots.begin(), roots.end(), r) == roots.end()) roots.push_back(r);
  }
  int changed = 0;
  for (int r : roots) {
    const std::vector<int> chain = Subtree(km, r);
    std::vector<bool> in_chain(n, false);
    for (int j : chain) in_chain[j] = true;
    std::vector<std::uint8_t> others(ctx.data.points.size(), 0);
    for (int j = 0; j < n; ++j)
      if (!in_chain[j])
        ClaimExplainedPoints(Single(ctx.model.segment(j), (*est)[j]), ctx.View(others.data()), o.claim_distance,
                             o.claim_normal_dot, &others);
    const FrameDataView left = ctx.View(others.data());
    const SegmentSurface& seg = ctx.model.segment(r);
    const Eigen::Isometry3d neutral = (*est)[km.parent(r)] * km.parent_from_fixed(r);
    auto placed = [&](const Eigen::Matrix3d& local) {
      Eigen::Isometry3d w = neutral;
      w.linear() = neutral.linear() * local;
      return w;
    };
    const Eigen::Matrix3d current = neutral.linear().transpose() * (*est)[r].linear();
    const std::vector<std::pair<double, Eigen::Matrix3d>> grid = RankedGrid(ctx, r, neutral, left);
    std::vector<Eigen::Matrix3d> tried = {current};
    int best_inliers = SubtreeInliers(ctx, chain, *est, left);
    std::vector<Eigen::Isometry3d> best = *est;
    std::vector<SegmentFitSummary> best_summaries = *summaries;
    int starts = 0;
    for (std::size_t g = 0; g < grid.size() && starts < o.limb_recovery_starts; ++g) {
      if (!FarFromAll(grid[g].second, tried)) continue;
      tried.push_back(grid[g].second);
      ++starts;
      std::vector<Eigen::Isometry3d> w = *est;
      std::vector<SegmentFitSummary> sums = *summaries;
      const Eigen::Isometry3d w0 = placed(grid[g].second);
      const BodyFitResult fr =
          FitBody(Single(seg, w0), IcpMotion::kRotationAboutPivot, neutral.translation(), left, o.segment);
      w[r] = fr.delta * w0;
      sums[r] = SegmentFitSummary{};
      sums[r].iterations = fr.iterations;
      sums[r].converged = fr.converged;
      std::vector<std::uint8_t> claimed = others;
      ClaimExplainedPoints(Single(seg, w[r]), ctx.View(claimed.data()), o.claim_distance, o.claim_normal_dot, &claimed);
      FitInOrder(ctx, chain.begin() + 1, chain.end(), &w, &claimed, &sums);
      const int inliers = SubtreeInliers(ctx, chain, w, left);
      if (inliers > best_inliers) {
        best_inliers = inliers;
        best = std::move(w);
        best_summaries = std::move(sums);
      }
    }
    if (best[r].isApprox((*est)[r])) continue;
    for (int j : chain) {
      (*est)[j] = best[j];
      (*summaries)[j] = best_summaries[j];
      (*summaries)[j].retries += starts;
    }
    ++changed;
  }
  return changed;
}

// The paper's hierarchy from one root placement: every joint's world placement (full rotations).
std::vector<Eigen::Isometry3d> SolveHierarchy(const FrameContext& ctx, const Hypothesis& h,
                                              std::vector<SegmentFitSummary>* summaries) {
  const KinematicModel& km = ctx.model.kinematics();
  const FrameFitOptions& o = ctx.options;
  const int n = km.JointCount();
  summaries->assign(n, SegmentFitSummary{});
  std::vector<std::uint8_t> claimed(ctx.data.points.size(), 0);
  std::vector<Eigen::Isometry3d> est(n, Eigen::Isometry3d::Identity());
  est[0] = h.world_from_root;
  ClaimExplainedPoints(Single(ctx.model.segment(0), est[0]), ctx.View(claimed.data()), o.claim_distance,
                       o.claim_normal_dot, &claimed);
  const std::vector<int>& order = km.BreadthFirstOrder();  // the root first
  FitInOrder(ctx, order.begin() + 1, order.end(), &est, &claimed, summaries);
  return est;
}

// From estimated placements to the result: DOF shifting and limits, forward kinematics, figures.
FrameFit Finish(const FrameContext& ctx, const Hypothesis& h, const std::vector<Eigen::Isometry3d>& est,
                const std::vector<SegmentFitSummary>& summaries, bool explain) {
  const KinematicModel& km = ctx.model.kinematics();
  const int n = km.JointCount();
  FrameFit fit;
  fit.segments = summaries;
  fit.from_start_pose = h.from_start;
  std::vector<Eigen::Matrix3d> world_R(n);
  for (int j = 0; j < n; ++j) world_R[j] = est[j].linear();
  fit.pose = ShiftDofsToParents(km, est[0].translation(), world_R, ctx.options.dof, &fit.dof);
  fit.world_from_joint = ForwardKinematics(km, fit.pose);
  Evaluate(ctx, &fit, explain);
  return fit;
}

void SetStatus(const FrameFitOptions& o, const KinematicModel& km, FrameFit* fit) {
  char buf[256];
  if (fit->inlier_ratio < o.failed_inlier_ratio) {
    fit->status = FitStatus::kFailed;
    std::snprintf(buf, sizeof buf, "only %.0f%% of the template matched the hull (below %.0f%%)",
                  100 * fit->inlier_ratio, 100 * o.failed_inlier_ratio);
    fit->reason = buf;
  } else if (fit->inlier_ratio < o.poor_inlier_ratio) {
    fit->status = FitStatus::kPoor;
    int worst = 0;
    for (int j = 1; j < km.JointCount(); ++j)
      if (fit->segments[j].inlier_ratio < fit->segments[worst].inlier_ratio) worst = j;
    std::snprintf(buf, sizeof buf, "%.0f%% of the template matched the hull (below %.0f%%); worst segment %s at %.0f%%",
                  100 * fit->inlier_ratio, 100 * o.poor_inlier_ratio, km.name(worst).c_str(),
                  100 * fit->segments[worst].inlier_ratio);
    fit->reason = buf;
  } else {
    fit->status = FitStatus::kOk;
    fit->reason.clear();
    for (int j = 0; j < km.JointCount(); ++j) {
      if (fit->segments[j].samples > 0 && fit->segments[j].inlier_ratio < o.segment_poor_ratio) {
        fit->status = FitStatus::kPoor;
        std::snprintf(buf, sizeof buf, "segment %s matched the hull with only %.0f%% of its points (below %.0f%%)",
                      km.name(j).c_str(), 100 * fit->segments[j].inlier_ratio, 100 * o.segment_poor_ratio);
        fit->reason = buf;
        break;
      }
    }
  }
}

// A fit good enough that no other root hypothesis need be solved: ok, every segment matching well.
bool Confident(const FrameFitOptions& o, const KinematicModel& km, const FrameFit& fit) {
  if (o.accept_segment_ratio >= 1) return false;
  FrameFit status = fit;
  SetStatus(o, km, &status);
  if (status.status != FitStatus::kOk) return false;
  for (int j = 0; j < km.JointCount(); ++j)
    if (fit.segments[j].samples > 0 && fit.segments[j].inlier_ratio < o.accept_segment_ratio) return false;
  return true;
}

bool SameHypothesis(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.translation() - b.translation()).norm() < 0.03 &&
         Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle() < 10 * kPi / 180;
}

}  // namespace

const char* ToString(FitStatus s) {
  switch (s) {
    case FitStatus::kOk: return "ok";
    case FitStatus::kPoor: return "poor";
    case FitStatus::kFailed: return "failed";
  }
  return "?";
}

std::string FrameFitOptions::Check() const {
  std::string e = root.Check();
  if (!e.empty()) return "root schedule: " + e;
  e = segment.Check();
  if (!e.empty()) return "segment schedule: " + e;
  e = dof.Check();
  if (!e.empty()) return "dof: " + e;
  e = refine.Check();
  if (!e.empty()) return "refine: " + e;
  if (root_yaw_candidates < 1) return "'root_yaw_candidates' must be at least 1.";
  if (root_hypotheses < 1) return "'root_hypotheses' must be at least 1.";
  if (root_ranking_iterations < 1) return "'root_ranking_iterations' must be at least 1.";
  if (root_trunk_segments < 0) return "'root_trunk_segments' must be >= 0.";
  if (!(root_refit_start_distance > 0)) return "'root_refit_start_distance' must be positive.";
  if (!(data_spacing > 0)) return "'data_spacing' must be positive.";
  if (!(claim_distance > 0)) return "'claim_distance' must be positive.";
  if (!(claim_normal_dot >= -1 && claim_normal_dot <= 1)) return "'claim_normal_dot' must be in [-1, 1].";
  if (!(accept_segment_ratio >= 0 && accept_segment_ratio <= 1)) return "'accept_segment_ratio' must be in [0, 1].";
  if (!(segment_retry_ratio >= 0 && segment_retry_ratio <= 1)) return "'segment_retry_ratio' must be in [0, 1].";
  if (!(poor_inlier_ratio >= 0 && poor_inlier_ratio <= 1)) return "'poor_inlier_ratio' must be in [0, 1].";
  if (!(failed_inlier_ratio >= 0 && failed_inlier_ratio <= poor_inlier_ratio))
    return "'failed_inlier_ratio' must be in [0, poor_inlier_ratio].";
  if (!(inlier_distance > 0)) return "'inlier_distance' must be positive.";
  if (!(segment_poor_ratio >= 0 && segment_poor_ratio <= 1)) return "'segment_poor_ratio' must be in [0, 1].";
  if (limb_recovery_starts < 0) return "'limb_recovery_starts' must be >= 0.";
  if (coarse_starts < 0) return "'coarse_starts' must be >= 0.";
  if (!(coarse_accept_ratio >= 0 && coarse_accept_ratio <= 1)) return "'coarse_accept_ratio' must be in [0, 1].";
  if (coarse_directions < 4) return "'coarse_directions' must be at least 4.";
  if (!(coarse_gate > 0)) return "'coarse_gate' must be positive.";
  if (min_data_points < 1) return "'min_data_points' must be at least 1.";
  return "";
}

std::string FrameFit::Summary() const {
  char buf[256];
  std::snprintf(buf, sizeof buf, "%s: inliers %.1f%%, data explained %.1f%%, residual %.1f mm, %d hypotheses%s%s, %.1f ms%s%s",
                ToString(status), 100 * inlier_ratio, 100 * data_explained, 1000 * residual_rms, hypotheses,
                recovered ? ", recovered" : "", from_start_pose ? ", from the start pose" : "", 1000 * seconds,
                reason.empty() ? "" : ": ", reason.c_str());
  return buf;
}

FrameFit FitFrame(const IcpModel& model, const std::vector<Eigen::Vector3f>& points,
                  const std::vector<Eigen::Vector3f>& normals, const FrameFitOptions& options, const BodyPose* start) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::string problem = options.Check();
  if (!problem.empty()) throw InputError("frame fit options: " + problem);
  if (points.size() != normals.size())
    throw InputError("frame fit: " + std::to_string(points.size()) + " points but " + std::to_string(normals.size()) +
                     " normals.");
  const KinematicModel& km = model.kinematics();
  if (start) CheckPoseFitsModel(km, *start, "frame fit start pose");
  auto seconds = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };

  if (int(points.size()) < options.min_data_points) {
    FrameFit fit;
    fit.status = FitStatus::kFailed;
    fit.reason = "the hull has only " + std::to_string(points.size()) + " surface points (at least " +
                 std::to_string(options.min_data_points) + " needed)";
    fit.pose = start ? *start : NeutralPose(km);
    fit.world_from_joint = ForwardKinematics(km, fit.pose);
    fit.segments.resize(km.JointCount());
    fit.seconds = seconds();
    return fit;
  }

  FrameContext ctx{model, options, start, {}};
  for (int i : SubsampleBySpacing(points, options.data_spacing)) {
    ctx.data.points.push_back(points[i]);
    ctx.data.normals.push_back(normals[i]);
  }
  ctx.data.tree = PointTree(ctx.data.points);

  // Root starts: the start pose's root, then the template moved onto the data's centroid and turned
  // about the vertical through the root.
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3f& p : points) centroid += p.cast<double>();
  centroid /= double(points.size());
  const Eigen::Isometry3d root_neutral = km.world_from_fixed_neutral(0);
  const Eigen::Vector3d root_at = root_neutral.translation() + (centroid - model.neutral_centroid());
  std::vector<Hypothesis> starts;
  if (start) {
    Hypothesis h;
    h.world_from_root = ForwardKinematics(km, *start)[0];
    h.from_start = true;
    starts.push_back(h);
  }
  for (int k = 0; k < options.root_yaw_candidates; ++k) {
    Hypothesis h;
    const double yaw = 2 * kPi * k / options.root_yaw_candidates;
    h.world_from_root.linear() = Eigen::AngleAxisd(yaw, model.up()).toRotationMatrix() * root_neutral.linear();
    h.world_from_root.translation() = root_at;
    starts.push_back(h);
  }
  // Every start gets a short root ICP to rank it; the hypotheses carried on are then fitted fully.
  const FrameDataView free_view = ctx.View(nullptr);
  IcpSchedule ranking = options.root;
  ranking.max_iterations = std::min(ranking.max_iterations, options.root_ranking_iterations);
  ranking.max_samples = std::min(ranking.max_samples, 80);
  ranking.max_data_points = std::min(ranking.max_data_points, 150);
  std::vector<Hypothesis> fitted;
  // A pelvis looks much the same from the front and the back; what tells them apart is the rest of
  // the body (feet point forward, the face and chest differ from the back). So a root fit is ranked
  // by its own inlier ratio plus that of the whole template hanging from it in the neutral pose.
  const std::vector<Eigen::Isometry3d> neutral_world = ForwardKinematics(km, NeutralPose(km));
  auto body_score = [&](const Eigen::Isometry3d& world_from_root) {
    const Eigen::Isometry3d motion = world_from_root * neutral_world[0].inverse(Eigen::Isometry);
    double sum = 0;
    int count = 0;
    for (int j = 1; j < km.JointCount(); ++j) {
      const SegmentSurface& seg = model.segment(j);
      const double w = double(seg.samples.size());
      sum += w * QuickScore(seg, motion * neutral_world[j], free_view, options.coarse_gate * 2, 0.0);
      count += int(seg.samples.size());
    }
    return count ? sum / count : 0.0;
  };
  auto fit_root = [&](const Hypothesis& s, const IcpSchedule& schedule) {
    const IcpBody body = Single(model.segment(0), s.world_from_root);
    const BodyFitResult r = FitBody(body, IcpMotion::kFree, Eigen::Vector3d::Zero(), free_view, schedule);
    Hypothesis h = s;
    h.world_from_root = r.delta * s.world_from_root;
    h.score = r.inlier_ratio + body_score(h.world_from_root) - r.rms;  // rms in metres: a tie-breaker
    return h;
  };
  // The trunk: the root and the chain of joints above it (lower torso, abdomen, chest), rigid in the
  // neutral pose. A pelvis alone is a short, round piece that slides along thighs merged with it (a
  // squat); the trunk's length and its chest fix where the pelvis sits and which way it faces.
  std::vector<int> trunk = {0};
  for (int j = 0; int(trunk.size()) <= options.root_trunk_segments;) {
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
  auto rank_root = [&](const Hypothesis& s) {
    if (trunk.size() < 2) return fit_root(s, ranking);
    IcpBody body;
    const Eigen::Isometry3d motion = s.world_from_root * neutral_world[0].inverse(Eigen::Isometry);
    for (int j : trunk) {
      body.parts.push_back(&model.segment(j));
      body.world_from_part.push_back(motion * neutral_world[j]);
    }
    IcpSchedule trunk_schedule = ranking;
    trunk_schedule.evaluate = false;  // only its motion is used: the root is fitted and ranked next
    const BodyFitResult r = FitBody(body, IcpMotion::kFree, Eigen::Vector3d::Zero(), free_view, trunk_schedule);
    Hypothesis trunk_fit = s;
    trunk_fit.world_from_root = r.delta * s.world_from_root;
    // Then the root alone from there (the spine need not be straight), ranked as before.
    return fit_root(trunk_fit, ranking);
  };
  // Both ways from every start: the rigid trunk can miss when the spine is bent far, the root alone
  // when it is merged with the thighs; the ranking below picks between them.
  for (const Hypothesis& s : starts) {
    fitted.push_back(fit_root(s, ranking));
    if (trunk.size() > 1) fitted.push_back(rank_root(s));
  }
  // Best first; the start pose's hypothesis leads when it fits as well as any.
  std::vector<int> order(fitted.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = int(i);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return fitted[a].score > fitted[b].score; });
  std::vector<Hypothesis> distinct;
  for (int i : order) {
    bool dup = false;
    for (Hypothesis& d : distinct) {
      if (!SameHypothesis(d.world_from_root, fitted[i].world_from_root)) continue;
      dup = true;
      d.from_start = d.from_start || fitted[i].from_start;  // the same root as the start pose's
    }
    if (!dup) distinct.push_back(fitted[i]);
  }
  if (start && !distinct.empty() && !distinct[0].from_start) {
    // Tracking: prefer the previous frame's root unless another start is clearly better.
    for (std::size_t i = 1; i < distinct.size(); ++i)
      if (distinct[i].from_start && distinct[i].score > distinct[0].score - 0.05) std::swap(distinct[0], distinct[i]);
  }

  // The hypotheses carried on: the best, then preferably ones turned more than 90 degrees from
  // those already chosen (a body seen from behind looks much like one seen from the front).
  auto yaw_of = [&](const Hypothesis& h) {
    const Eigen::Vector3d x = h.world_from_root.linear().col(0);
    return std::atan2(x.y(), x.x());
  };
  std::vector<int> chosen;
  std::vector<bool> used(distinct.size(), false);
  while (int(chosen.size()) < options.root_hypotheses && chosen.size() < distinct.size()) {
    int pick = -1;
    for (std::size_t i = 0; i < distinct.size() && pick < 0; ++i) {
      if (used[i]) continue;
      bool far = true;
      for (int c : chosen) far = far && std::abs(WrapAngle(yaw_of(distinct[i]) - yaw_of(distinct[c]))) > kPi / 2;
      if (far) pick = int(i);
    }
    for (std::size_t i = 0; i < distinct.size() && pick < 0; ++i)
      if (!used[i]) pick = int(i);
    used[pick] = true;
    chosen.push_back(pick);
  }

  // Each chosen hypothesis: full root fit and the hierarchy; the best is refined.
  int solved = 0;
  // A refined fit is always explained (it may be the answer); an unrefined one only when compared.
  // The full root fit goes on from where the ranking left the root, twice: with root's wide first
  // gate (a start still far off, a deep squat) and with a narrow one (a pelvis merged with the
  // thighs and belly in a crouch slides off under a wide gate). When they part, both get the
  // hierarchy and the whole body's match decides.
  IcpSchedule root_refit = options.root;
  root_refit.start_distance = std::max(root_refit.end_distance,
                                       std::min(root_refit.start_distance, options.root_refit_start_distance));
  auto solve = [&](int i, bool refine, FrameFit* out) {
    const Hypothesis ranked = distinct[i];
    distinct[i] = fit_root(ranked, options.root);
    std::vector<SegmentFitSummary> summaries;
    std::vector<Eigen::Isometry3d> est = SolveHierarchy(ctx, distinct[i], &summaries);
    ++solved;
    if (root_refit.start_distance < options.root.start_distance) {
      const Hypothesis narrow = fit_root(ranked, root_refit);
      if (!SameHypothesis(narrow.world_from_root, distinct[i].world_from_root)) {
        std::vector<SegmentFitSummary> narrow_summaries;
        std::vector<Eigen::Isometry3d> narrow_est = SolveHierarchy(ctx, narrow, &narrow_summaries);
        ++solved;
        FrameFit a = Finish(ctx, distinct[i], est, summaries, true);
        FrameFit b = Finish(ctx, narrow, narrow_est, narrow_summaries, true);
        if (Score(b) > Score(a)) {
          distinct[i] = narrow;
          est = std::move(narrow_est);
          summaries = std::move(narrow_summaries);
        }
      }
    }
    RefineResult rr;
    if (refine) rr = RefineArticulated(model, ctx.data, options.refine, &est);
    *out = Finish(ctx, distinct[i], est, summaries, refine);
    out->refine = rr;
    return est;
  };
  FrameFit best;
  std::vector<Eigen::Isometry3d> best_est;
  int best_i = -1;
  for (std::size_t c = 0; c < chosen.size(); ++c) {
    const int i = chosen[c];
    FrameFit f;
    std::vector<Eigen::Isometry3d> est = solve(i, chosen.size() == 1, &f);
    if (best_i >= 0) {
      if (c == 1) ExplainData(ctx, &best);
      ExplainData(ctx, &f);
    }
    if (best_i < 0 || Score(f) > Score(best)) {
      best = std::move(f);
      best_est = std::move(est);
      best_i = i;
    }
    if (c == 0 && chosen.size() > 1 && Confident(options, km, best)) {
      // The turned-round hypotheses only ever won over a first fit that matched some segment
      // poorly; this one did not. They stay available to the recovery below.
      for (std::size_t r = 1; r < chosen.size(); ++r) used[chosen[r]] = false;
      break;
    }
  }
  if (chosen.size() > 1) {
    std::vector<SegmentFitSummary> summaries = best.segments;
    best.refine = RefineArticulated(model, ctx.data, options.refine, &best_est);
    const RefineResult rr = best.refine;
    best = Finish(ctx, distinct[best_i], best_est, summaries, true);
    best.refine = rr;
  }
  SetStatus(options, km, &best);
  // Recovery. When the trunk matched, what failed is a limb: its chain is refitted from more starts
  // (cheap: a few segments). A frame still poor (or whose trunk failed) has the root searched again:
  // every other root orientation gets the whole hierarchy, then lower, pitched starts.
  std::vector<bool> in_trunk(std::size_t(km.JointCount()), false);
  for (int j : trunk) in_trunk[std::size_t(j)] = true;
  bool trunk_matched = best.status != FitStatus::kFailed;
  for (int j : trunk)
    trunk_matched = trunk_matched && best.segments[j].inlier_ratio >= options.accept_segment_ratio;
  bool search_root = options.recover && best.status != FitStatus::kOk;
  if (search_root && trunk_matched && options.limb_recovery_starts > 0) {
    std::vector<Eigen::Isometry3d> est = best.world_from_joint;
    std::vector<SegmentFitSummary> summaries = best.segments;
    if (RefitPoorLimbs(ctx, in_trunk, best, &est, &summaries) > 0) {
      const RefineResult rr = RefineArticulated(model, ctx.data, options.refine, &est);
      FrameFit f = Finish(ctx, distinct[best_i], est, summaries, true);
      f.refine = rr;
      if (Score(f) > Score(best)) {
        best = std::move(f);
        best.recovered = true;
      }
      SetStatus(options, km, &best);
      search_root = !options.limb_recovery_only;
    }
  }
  search_root = search_root && best.status != FitStatus::kOk;
  if (search_root) {
    for (int i = 0; i < int(distinct.size()); ++i) {
      if (used[i]) continue;
      FrameFit f;
      solve(i, true, &f);
      if (Score(f) > Score(best)) {
        best = std::move(f);
        best.recovered = true;
      }
    }
    SetStatus(options, km, &best);
  }
  int extra_starts = 0;
  if (search_root && best.status != FitStatus::kOk) {
    // Still poor: the pelvis may be far from where a standing template puts it (a deep squat lowers
    // it, pushes it back and tips it forward). Try the best orientations again from lower, further
    // back and pitched-forward starts, ranked like the others; the best few get the whole hierarchy.
    std::vector<Hypothesis> wide;
    int bases = 0;
    for (std::size_t i = 0; i < distinct.size() && bases < 3; ++i, ++bases) {
      const Hypothesis& b = distinct[i];
      const Eigen::Matrix3d R = b.world_from_root.linear();
      Eigen::Vector3d back = -R.col(0);
      back -= back.dot(model.up()) * model.up();
      if (back.norm() > 1e-6) back.normalize();
      for (double down : {0.15, 0.3})
        for (double behind : {0.0, 0.12})
          for (double pitch_deg : {35.0, 70.0}) {
            Hypothesis h = b;
            h.world_from_root.linear() = R * AxisRotation(1, pitch_deg * kPi / 180);
            h.world_from_root.translation() = b.world_from_root.translation() - down * model.up() + behind * back;
            wide.push_back(fit_root(h, ranking));
            if (trunk.size() > 1) wide.push_back(rank_root(h));
          }
    }
    extra_starts = int(wide.size());
    std::stable_sort(wide.begin(), wide.end(), [](const Hypothesis& a, const Hypothesis& b) { return a.score > b.score; });
    const std::size_t first_wide = distinct.size();
    for (std::size_t i = 0; i < wide.size() && i < 3; ++i) distinct.push_back(wide[i]);
    for (std::size_t i = first_wide; i < distinct.size(); ++i) {
      FrameFit f;
      solve(int(i), true, &f);
      if (Score(f) > Score(best)) {
        best = std::move(f);
        best.recovered = true;
      }
    }
    SetStatus(options, km, &best);
  }
  best.root_candidates = int(starts.size()) + extra_starts;
  best.hypotheses = solved;
  best.seconds = seconds();
  return best;
}

}  // namespace hullcap
