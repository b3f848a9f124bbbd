// FitFrame as its steps (docs/icp.md, "One frame"): the frame's data; the root starts, ranked;
// the hypotheses chosen and solved (root fit, hierarchy, refinement); recovery; the status. The
// steps' pieces live beside this file: root_hypotheses.cpp, segment_hierarchy.cpp,
// frame_recovery.cpp, frame_figures.cpp (icp/internal/frame_fit.h declares them).
#include "icp/hierarchical_icp.h"

#include "common/input_error.h"
#include "icp/internal/frame_fit.h"
#include "skeleton/forward_kinematics.h"

#include <algorithm>
#include <chrono>
#include <cstdio>

namespace hullcap {

using namespace fit_internal;

namespace {

// One frame's search over root hypotheses, as the steps leave it.
struct FrameSearch {
  std::vector<Hypothesis> distinct;         // ranked, distinct root placements (then the wide starts)
  std::vector<bool> used;                   // per entry of distinct (as chosen): solved or left to recovery
  int solved = 0;                           // full hierarchies solved
  FrameFit best;                            // the answer so far
  std::vector<Eigen::Isometry3d> best_est;  // its joint placements before DOF shifting
  int best_i = -1;                          // its hypothesis in distinct
  // Tracking's first try, solved before the full search (SolveStartPoseFirst): when the full search
  // chooses the same root hypothesis (SameHypothesis), its root fit and hierarchy are taken from
  // here, not solved again.
  struct Solved {
    bool valid = false;
    Hypothesis ranked;                         // the ranked placement it was solved from
    Hypothesis root;                           // the placement kept by its root fit
    std::vector<Eigen::Isometry3d> est;        // joint placements from the hierarchy, unrefined
    std::vector<SegmentFitSummary> summaries;
    int hierarchies = 0;                       // hierarchies it took (1, or 2 when the root refits parted)
    bool reused = false;
  } presolved;
};

// A hull with too few points cannot be fitted: failed at once, with the start's (or neutral) pose.
FrameFit TooFewPoints(const IcpModel& model, std::size_t points, const FrameFitOptions& options,
                      const BodyPose* start) {
  const KinematicModel& km = model.kinematics();
  FrameFit fit;
  fit.status = FitStatus::kFailed;
  fit.reason = "the hull has only " + std::to_string(points) + " surface points (at least " +
               std::to_string(options.min_data_points) + " needed)";
  fit.pose = start ? *start : NeutralPose(km);
  fit.world_from_joint = ForwardKinematics(km, fit.pose);
  fit.segments.resize(km.JointCount());
  return fit;
}

// The frame's data: the hull's points thinned to data_spacing (an even density the fits' budgets
// stride over), in one KD-tree every fit of the frame shares.
void BuildFrameData(const std::vector<Eigen::Vector3f>& points, const std::vector<Eigen::Vector3f>& normals,
                    double spacing, SparseData* data) {
  data->points.clear();
  data->normals.clear();
  for (int i : SubsampleBySpacing(points, spacing)) {
    data->points.push_back(points[i]);
    data->normals.push_back(normals[i]);
  }
  data->tree = PointTree(data->points);
}

// One hypothesis solved: the full root fit goes on from where the ranking left the root, twice:
// with root's wide first gate (a start still far off, a deep squat) and with the narrow
// root_refit_start_distance (a pelvis merged with the thighs and belly in a crouch slides off under
// a wide gate); when they part, both get the hierarchy and the whole body's match decides. Then the
// articulated refinement when `refine`. distinct[i] becomes the root placement kept; *out the
// finished fit (explained when refined: it may be the answer). Returns the joint placements.
std::vector<Eigen::Isometry3d> SolveHypothesis(const FrameContext& ctx, const RootRanker& ranker, int i, bool refine,
                                               FrameSearch* search, FrameFit* out) {
  const FrameFitOptions& o = ctx.options;
  std::vector<Hypothesis>& distinct = search->distinct;
  std::vector<SegmentFitSummary> summaries;
  std::vector<Eigen::Isometry3d> est;
  FrameSearch::Solved& pre = search->presolved;
  // The first try's solve stands for a ranked placement that is the same hypothesis (a turned start
  // that converged onto the start pose's root may have ranked a little higher and replaced it).
  if (pre.valid && !pre.reused && SameHypothesis(pre.ranked.world_from_root, distinct[i].world_from_root, o.root_search)) {
    distinct[i] = pre.root;
    est = pre.est;
    summaries = pre.summaries;
    search->solved += pre.hierarchies;
    pre.reused = true;
  } else {
    IcpSchedule root_refit = o.root;
    root_refit.start_distance =
        std::max(root_refit.end_distance, std::min(root_refit.start_distance, o.root_refit_start_distance));
    const Hypothesis ranked = distinct[i];
    distinct[i] = ranker.FitRoot(ranked, o.root);
    est = SolveHierarchy(ctx, distinct[i], &summaries);
    ++search->solved;
    if (root_refit.start_distance < o.root.start_distance) {
      const Hypothesis narrow = ranker.FitRoot(ranked, root_refit);
      if (!SameHypothesis(narrow.world_from_root, distinct[i].world_from_root, o.root_search)) {
        std::vector<SegmentFitSummary> narrow_summaries;
        std::vector<Eigen::Isometry3d> narrow_est = SolveHierarchy(ctx, narrow, &narrow_summaries);
        ++search->solved;
        FrameFit a = Finish(ctx, distinct[i], est, summaries, true);
        FrameFit b = Finish(ctx, narrow, narrow_est, narrow_summaries, true);
        if (Score(b) > Score(a)) {
          distinct[i] = narrow;
          est = std::move(narrow_est);
          summaries = std::move(narrow_summaries);
        }
      }
    }
  }
  RefineResult rr;
  if (refine) rr = RefineArticulated(ctx.model, ctx.data, o.refine, &est);
  *out = Finish(ctx, distinct[i], est, summaries, refine);
  out->refine = rr;
  return est;
}

// The chosen hypotheses solved in turn, the best whole-body match kept, and refined. A lone
// hypothesis is refined as it is solved; of several, only the winner is. The turned-round
// hypotheses only ever won over a first fit that matched some segment poorly (Confident): after a
// confident first fit they are not solved, and stay available to the recovery.
void SolveChosen(const FrameContext& ctx, const RootRanker& ranker, const std::vector<int>& chosen,
                 FrameSearch* search) {
  const KinematicModel& km = ctx.model.kinematics();
  FrameFit& best = search->best;
  for (std::size_t c = 0; c < chosen.size(); ++c) {
    const int i = chosen[c];
    FrameFit f;
    std::vector<Eigen::Isometry3d> est = SolveHypothesis(ctx, ranker, i, chosen.size() == 1, search, &f);
    if (search->best_i >= 0) {
      // An unrefined fit is explained only when compared.
      if (c == 1) ExplainData(ctx, &best);
      ExplainData(ctx, &f);
    }
    if (search->best_i < 0 || Score(f) > Score(best)) {
      best = std::move(f);
      search->best_est = std::move(est);
      search->best_i = i;
    }
    if (c == 0 && chosen.size() > 1 && Confident(ctx.options, km, best)) {
      for (std::size_t r = 1; r < chosen.size(); ++r) search->used[chosen[r]] = false;
      break;
    }
  }
  if (chosen.size() > 1) {
    std::vector<SegmentFitSummary> summaries = best.segments;
    best.refine = RefineArticulated(ctx.model, ctx.data, ctx.options.refine, &search->best_est);
    const RefineResult rr = best.refine;
    best = Finish(ctx, search->distinct[search->best_i], search->best_est, summaries, true);
    best.refine = rr;
  }
}

// Tracking's first try: the start pose's root ranked both ways and the better one solved as the
// full search solves its first hypothesis (unrefined, then Confident decides; refined when kept).
// Returns whether it is the answer (then in search->best); if not, search->presolved holds the
// solve and *ranked_start the start's ranked fits, for the full search to reuse.
bool SolveStartPoseFirst(const FrameContext& ctx, const RootRanker& ranker, const Hypothesis& start,
                         FrameSearch* search, std::vector<Hypothesis>* ranked_start) {
  const FrameFitOptions& o = ctx.options;
  const KinematicModel& km = ctx.model.kinematics();
  ranker.Rank(start, ranked_start);
  search->distinct = DistinctHypotheses(*ranked_start, true, o.root_search);
  const Hypothesis ranked = search->distinct[0];
  FrameFit f;
  std::vector<Eigen::Isometry3d> est = SolveHypothesis(ctx, ranker, 0, false, search, &f);
  if (!Confident(o, km, f)) {
    FrameSearch::Solved& pre = search->presolved;
    pre.valid = true;
    pre.ranked = ranked;
    pre.root = search->distinct[0];
    pre.est = std::move(est);
    pre.summaries = f.segments;  // as SolveChosen passes a compared fit's on to its refinement
    pre.hierarchies = search->solved;
    return false;
  }
  const std::vector<SegmentFitSummary> summaries = f.segments;
  const RefineResult rr = RefineArticulated(ctx.model, ctx.data, o.refine, &est);
  search->best = Finish(ctx, search->distinct[0], est, summaries, true);
  search->best.refine = rr;
  SetStatus(o, km, &search->best);
  return true;
}

// Whether the trunk (root and the segments above it) matched: then what failed is a limb.
bool TrunkMatched(const FrameFit& fit, const std::vector<int>& trunk, const FrameFitOptions& o) {
  bool matched = fit.status != FitStatus::kFailed;
  for (int j : trunk) matched = matched && fit.segments[j].inlier_ratio >= o.accept_segment_ratio;
  return matched;
}

// Recovery aimed at a limb: each poorly matched chain refitted from more starts (RefitPoorLimbs;
// cheap: a few segments), the whole refined again and kept when it matches better. Returns whether
// a chain was refitted.
bool RecoverPoorLimbs(const FrameContext& ctx, const std::vector<int>& trunk, FrameSearch* search) {
  const KinematicModel& km = ctx.model.kinematics();
  FrameFit& best = search->best;
  std::vector<bool> in_trunk(std::size_t(km.JointCount()), false);
  for (int j : trunk) in_trunk[std::size_t(j)] = true;
  std::vector<Eigen::Isometry3d> est = best.world_from_joint;
  std::vector<SegmentFitSummary> summaries = best.segments;
  if (RefitPoorLimbs(ctx, in_trunk, best, &est, &summaries) == 0) return false;
  const RefineResult rr = RefineArticulated(ctx.model, ctx.data, ctx.options.refine, &est);
  FrameFit f = Finish(ctx, search->distinct[search->best_i], est, summaries, true);
  f.refine = rr;
  if (Score(f) > Score(best)) {
    best = std::move(f);
    best.recovered = true;
  }
  SetStatus(ctx.options, km, &best);
  return true;
}

// Recovery by the root: every root hypothesis not yet solved (best ranked first, at most
// recovery.other_solved of them) gets the whole hierarchy and
// refinement; the best match is kept.
void SearchOtherRoots(const FrameContext& ctx, const RootRanker& ranker, FrameSearch* search) {
  const int limit = ctx.options.recovery.other_solved;  // -1: no limit
  int solved = 0;
  for (int i = 0; i < int(search->distinct.size()); ++i) {
    if (search->used[i]) continue;
    if (solved == limit) break;
    ++solved;
    FrameFit f;
    SolveHypothesis(ctx, ranker, i, true, search, &f);
    if (Score(f) > Score(search->best)) {
      search->best = std::move(f);
      search->best.recovered = true;
    }
  }
  SetStatus(ctx.options, ctx.model.kinematics(), &search->best);
}

// The last resort, for a frame still poor: the wide root starts (lower, further back, pitched
// forward; WideRootStarts), the best `wide_solved` of them solved like the others. Returns the
// number of wide starts ranked.
int SearchWideRoots(const FrameContext& ctx, const RootRanker& ranker, FrameSearch* search) {
  const std::vector<Hypothesis> wide = WideRootStarts(ctx, ranker, search->distinct);
  const std::size_t first_wide = search->distinct.size();
  for (std::size_t i = 0; i < wide.size() && i < std::size_t(ctx.options.recovery.wide_solved); ++i)
    search->distinct.push_back(wide[i]);
  for (std::size_t i = first_wide; i < search->distinct.size(); ++i) {
    FrameFit f;
    SolveHypothesis(ctx, ranker, int(i), true, search, &f);
    if (Score(f) > Score(search->best)) {
      search->best = std::move(f);
      search->best.recovered = true;
    }
  }
  SetStatus(ctx.options, ctx.model.kinematics(), &search->best);
  return int(wide.size());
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

std::string RootSearchOptions::Check() const {
  if (ranking_max_samples < 1) return "'ranking_max_samples' must be at least 1.";
  if (ranking_max_data_points < 1) return "'ranking_max_data_points' must be at least 1.";
  if (!(body_gate_scale > 0)) return "'body_gate_scale' must be positive.";
  if (!(body_normal_min_dot >= -1 && body_normal_min_dot <= 1)) return "'body_normal_min_dot' must be in [-1, 1].";
  if (!(start_pose_margin >= 0)) return "'start_pose_margin' must be >= 0.";
  if (!(same_distance > 0)) return "'same_distance' must be positive.";
  if (!(same_angle_degrees > 0 && same_angle_degrees <= 180)) return "'same_angle_degrees' must be in (0, 180].";
  if (!(turned_yaw_degrees >= 0 && turned_yaw_degrees <= 180)) return "'turned_yaw_degrees' must be in [0, 180].";
  return "";
}

std::string RecoveryOptions::Check() const {
  if (wide_bases < 0) return "'wide_bases' must be >= 0.";
  for (double d : wide_drops)
    if (!(d >= 0 && d <= 2)) return "every 'wide_drops' entry must be in [0, 2] metres.";
  for (double b : wide_backs)
    if (!(b >= 0 && b <= 1)) return "every 'wide_backs' entry must be in [0, 1] metres.";
  for (double p : wide_pitches_degrees)
    if (!(p >= -180 && p <= 180)) return "every 'wide_pitches_degrees' entry must be in [-180, 180].";
  if (wide_solved < 0) return "'wide_solved' must be >= 0.";
  if (other_solved < -1) return "'other_solved' must be -1 (all) or >= 0.";
  return "";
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
  e = root_search.Check();
  if (!e.empty()) return "root_search: " + e;
  e = recovery.Check();
  if (!e.empty()) return "recovery: " + e;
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
  if (!(coarse_hinge_step_degrees > 0)) return "'coarse_hinge_step_degrees' must be positive.";
  if (!(coarse_limit_margin_degrees >= 0)) return "'coarse_limit_margin_degrees' must be >= 0.";
  if (!(coarse_min_separation_degrees >= 0 && coarse_min_separation_degrees <= 180))
    return "'coarse_min_separation_degrees' must be in [0, 180].";
  if (quick_score_samples < 1) return "'quick_score_samples' must be at least 1.";
  if (segment_retry_starts < 0) return "'segment_retry_starts' must be >= 0.";
  if (min_data_points < 1) return "'min_data_points' must be at least 1.";
  return "";
}

CoarseGridSpec FrameFitOptions::CoarseGrid() const {
  CoarseGridSpec g;
  g.directions = coarse_directions;
  g.hinge_step_degrees = coarse_hinge_step_degrees;
  g.limit_margin_degrees = coarse_limit_margin_degrees;
  return g;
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
  FitWorkspace workspace;
  return FitFrame(model, points, normals, options, start, &workspace);
}

FrameFit FitFrame(const IcpModel& model, const std::vector<Eigen::Vector3f>& points,
                  const std::vector<Eigen::Vector3f>& normals, const FrameFitOptions& options, const BodyPose* start,
                  FitWorkspace* workspace) {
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
    FrameFit fit = TooFewPoints(model, points.size(), options, start);
    fit.seconds = seconds();
    return fit;
  }
  FitWorkspace local;
  FitWorkspace& ws = workspace ? *workspace : local;

  // The frame's data.
  BuildFrameData(points, normals, options.data_spacing, &ws.data);
  ws.coarse_rotations.resize(std::size_t(km.JointCount()));
  ws.coarse_ready.assign(std::size_t(km.JointCount()), 0);
  const FrameContext ctx{model, options, start, ws, ws.data, options.CoarseGrid()};

  const std::vector<int> trunk = TrunkJoints(model, options.root_trunk_segments);
  const RootRanker ranker(ctx, trunk);
  const std::vector<Hypothesis> starts = RootStarts(ctx, points);

  // Tracking: the start pose's root alone, kept when it fits confidently (most frames of a take).
  FrameSearch search;
  std::vector<Hypothesis> ranked_start;
  if (start && options.start_pose_first) {
    FrameSearch quick;
    if (SolveStartPoseFirst(ctx, ranker, starts.front(), &quick, &ranked_start)) {
      FrameFit& fit = quick.best;
      fit.root_candidates = 1;
      fit.hypotheses = quick.solved;
      fit.seconds = seconds();
      return std::move(fit);
    }
    search.presolved = std::move(quick.presolved);
  }

  // The root starts, ranked (the start's ranking kept from its first try); the distinct
  // placements best first.
  std::vector<Hypothesis> fitted = ranked_start;
  for (std::size_t k = ranked_start.empty() ? 0 : 1; k < starts.size(); ++k) ranker.Rank(starts[k], &fitted);
  search.distinct = DistinctHypotheses(fitted, start != nullptr, options.root_search);

  // The hypotheses carried on, solved; the best refined; its status.
  const std::vector<int> chosen = ChooseHypotheses(search.distinct, options, &search.used);
  SolveChosen(ctx, ranker, chosen, &search);
  SetStatus(options, km, &search.best);

  // Recovery, aimed at what failed: a poor limb when the trunk matched; then (unless
  // limb_recovery_only spared it) the root from every other hypothesis; then from the wide starts.
  bool search_root = options.recover && search.best.status != FitStatus::kOk;
  if (search_root && TrunkMatched(search.best, trunk, options) && options.limb_recovery_starts > 0 &&
      RecoverPoorLimbs(ctx, trunk, &search))
    search_root = !options.limb_recovery_only;
  search_root = search_root && search.best.status != FitStatus::kOk;
  if (search_root) SearchOtherRoots(ctx, ranker, &search);
  int extra_starts = 0;
  if (search_root && search.best.status != FitStatus::kOk) extra_starts = SearchWideRoots(ctx, ranker, &search);

  FrameFit& best = search.best;
  best.root_candidates = int(starts.size()) + extra_starts;
  best.hypotheses = search.solved + (search.presolved.valid && !search.presolved.reused ? search.presolved.hierarchies : 0);
  best.seconds = seconds();
  return std::move(best);
}

}  // namespace hullcap
