// Limb recovery: a frame whose trunk matched but some limb did not has that limb's chain fitted
// again from more starts while the rest of the body stays (cheaper than searching the root again).
#include "icp/internal/frame_fit.h"

#include <algorithm>

namespace hullcap {
namespace fit_internal {

namespace {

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

}  // namespace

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
    std::vector<std::uint8_t>& others = ctx.ws.others;
    others.assign(ctx.data.points.size(), 0);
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
    const double min_separation = Radians(o.coarse_min_separation_degrees);
    int starts = 0;
    for (std::size_t g = 0; g < grid.size() && starts < o.limb_recovery_starts; ++g) {
      if (!FarFromAll(grid[g].second, tried, min_separation)) continue;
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
      std::vector<std::uint8_t>& claimed = ctx.ws.chain_claimed;
      claimed = others;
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

}  // namespace fit_internal
}  // namespace hullcap
