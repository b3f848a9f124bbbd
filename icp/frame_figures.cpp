// A pose's figures against the frame's data (inliers, residual, data explained) and its status.
#include "icp/internal/frame_fit.h"

#include "skeleton/forward_kinematics.h"

#include <cmath>
#include <cstdio>

namespace hullcap {
namespace fit_internal {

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

}  // namespace fit_internal
}  // namespace hullcap
