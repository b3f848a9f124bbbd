// The paper's hierarchy (section 3.2): from a placed root, every other segment, parents before
// children, fitted by ICP that only rotates it about its joint centre, from its neutral rotation (and
// the start pose's) and, when those fit poorly, from the best of its coarse grid; each fitted segment
// then claims the data it explains, so no later segment uses it.
#include "icp/internal/frame_fit.h"

#include "skeleton/joint_rotation.h"

#include <algorithm>
#include <cmath>

namespace hullcap {
namespace fit_internal {

const std::vector<Eigen::Matrix3d>& FrameContext::CoarseRotationsOf(int j) const {
  if (const std::vector<Eigen::Matrix3d>* prepared = model.PreparedCoarseRotations(j, grid)) return *prepared;
  if (!ws.coarse_ready[std::size_t(j)]) {
    ws.coarse_rotations[std::size_t(j)] = CoarseRotations(model.kinematics(), j, grid);
    ws.coarse_ready[std::size_t(j)] = 1;
  }
  return ws.coarse_rotations[std::size_t(j)];
}

// Fraction of (about `samples`) samples with an unclaimed data point within `gate`, normals agreeing.
double QuickScore(const SegmentSurface& seg, const Eigen::Isometry3d& w, const FrameDataView& view, double gate,
                  double min_dot, int samples) {
  const Eigen::Matrix3f R = w.linear().cast<float>();
  const Eigen::Vector3f t = w.translation().cast<float>();
  const int stride = std::max<int>(1, int(seg.samples.size()) / samples);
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
  for (const Eigen::Matrix3d& R : ctx.CoarseRotationsOf(j)) {
    Eigen::Isometry3d w = neutral;
    w.linear() = neutral.linear() * R;
    grid.emplace_back(QuickScore(seg, w, view, o.coarse_gate, o.segment.normal_min_dot, o.quick_score_samples), R);
  }
  std::stable_sort(grid.begin(), grid.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  return grid;
}

// A start worth trying: at least min_angle (radians; coarse_min_separation_degrees) from every start tried.
bool FarFromAll(const Eigen::Matrix3d& R, const std::vector<Eigen::Matrix3d>& tried, double min_angle) {
  for (const Eigen::Matrix3d& t : tried)
    if (RotationAngleBetween(t, R) < min_angle) return false;
  return true;
}

namespace {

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
  const double min_separation = Radians(o.coarse_min_separation_degrees);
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
      if (!FarFromAll(grid[next].second, *have, min_separation)) continue;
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
    take_grid(o.segment_retry_starts, &tried, &more);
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

}  // namespace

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

// The paper's hierarchy from one root placement: every joint's world placement (full rotations).
std::vector<Eigen::Isometry3d> SolveHierarchy(const FrameContext& ctx, const Hypothesis& h,
                                              std::vector<SegmentFitSummary>* summaries) {
  const KinematicModel& km = ctx.model.kinematics();
  const FrameFitOptions& o = ctx.options;
  const int n = km.JointCount();
  summaries->assign(n, SegmentFitSummary{});
  std::vector<std::uint8_t>& claimed = ctx.ws.claimed;
  claimed.assign(ctx.data.points.size(), 0);
  std::vector<Eigen::Isometry3d> est(n, Eigen::Isometry3d::Identity());
  est[0] = h.world_from_root;
  ClaimExplainedPoints(Single(ctx.model.segment(0), est[0]), ctx.View(claimed.data()), o.claim_distance,
                       o.claim_normal_dot, &claimed);
  const std::vector<int>& order = km.BreadthFirstOrder();  // the root first
  FitInOrder(ctx, order.begin() + 1, order.end(), &est, &claimed, summaries);
  return est;
}

}  // namespace fit_internal
}  // namespace hullcap
