// Private to FitFrame's files (hierarchical_icp.cpp, root_hypotheses.cpp, segment_hierarchy.cpp,
// frame_recovery.cpp, frame_figures.cpp): what one frame's fit shares between its steps.
#pragma once

#include "icp/hierarchical_icp.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <vector>

namespace hullcap {
namespace fit_internal {

constexpr double kPi = 3.14159265358979323846;
inline double Radians(double degrees) { return degrees * kPi / 180; }

// A placement of the root, its rank, and whether it grew from the start pose.
struct Hypothesis {
  Eigen::Isometry3d world_from_root = Eigen::Isometry3d::Identity();
  double score = 0;
  bool from_start = false;
};

// One frame's fit: the model, the options, the optional start pose and the workspace that holds the
// frame's thinned data.
struct FrameContext {
  const IcpModel& model;
  const FrameFitOptions& options;
  const BodyPose* start;
  FitWorkspace& ws;
  const SparseData& data;  // ws.data: the frame's points thinned to options.data_spacing, with their tree
  CoarseGridSpec grid;     // options.CoarseGrid()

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
  // Joint j's coarse grid: the model's prepared one, else computed once this frame into ws.
  const std::vector<Eigen::Matrix3d>& CoarseRotationsOf(int j) const;
};

// Whole-body match: what hypotheses are compared by.
inline double Score(const FrameFit& f) { return f.inlier_ratio + f.data_explained; }

inline IcpBody Single(const SegmentSurface& s, const Eigen::Isometry3d& w) {
  IcpBody b;
  b.parts = {&s};
  b.world_from_part = {w};
  return b;
}

// --- frame_figures.cpp: a pose's figures against the frame's data, and its status.
void ExplainData(const FrameContext& ctx, FrameFit* fit);
void Evaluate(const FrameContext& ctx, FrameFit* fit, bool explain);
FrameFit Finish(const FrameContext& ctx, const Hypothesis& h, const std::vector<Eigen::Isometry3d>& est,
                const std::vector<SegmentFitSummary>& summaries, bool explain);
void SetStatus(const FrameFitOptions& o, const KinematicModel& km, FrameFit* fit);
bool Confident(const FrameFitOptions& o, const KinematicModel& km, const FrameFit& fit);

// --- segment_hierarchy.cpp: the paper's hierarchy of rotation-only segment fits.
double QuickScore(const SegmentSurface& seg, const Eigen::Isometry3d& w, const FrameDataView& view, double gate,
                  double min_dot, int samples);
std::vector<std::pair<double, Eigen::Matrix3d>> RankedGrid(const FrameContext& ctx, int j,
                                                           const Eigen::Isometry3d& neutral,
                                                           const FrameDataView& view);
bool FarFromAll(const Eigen::Matrix3d& R, const std::vector<Eigen::Matrix3d>& tried, double min_angle);
void FitInOrder(const FrameContext& ctx, std::vector<int>::const_iterator begin, std::vector<int>::const_iterator end,
                std::vector<Eigen::Isometry3d>* est, std::vector<std::uint8_t>* claimed,
                std::vector<SegmentFitSummary>* summaries);
std::vector<Eigen::Isometry3d> SolveHierarchy(const FrameContext& ctx, const Hypothesis& h,
                                              std::vector<SegmentFitSummary>* summaries);

// --- root_hypotheses.cpp: root starts, their ranking, and the choice of hypotheses.
std::vector<int> TrunkJoints(const IcpModel& model, int segments);
class RootRanker {
 public:
  RootRanker(const FrameContext& ctx, const std::vector<int>& trunk);
  // The root alone fitted from s with `schedule`, scored by its match plus the body's hanging from it.
  Hypothesis FitRoot(const Hypothesis& s, const IcpSchedule& schedule) const;
  // Ranks s both ways: the root alone, and (with a trunk) the trunk first, then the root alone.
  void Rank(const Hypothesis& s, std::vector<Hypothesis>* out) const;
  const IcpSchedule& ranking() const { return ranking_; }

 private:
  double BodyScore(const Eigen::Isometry3d& world_from_root) const;
  Hypothesis FitByTrunk(const Hypothesis& s) const;
  const FrameContext& ctx_;
  const std::vector<int>& trunk_;
  IcpSchedule ranking_;
  FrameDataView free_view_;
  Eigen::Isometry3d root_from_world_neutral_;
};
std::vector<Hypothesis> RootStarts(const FrameContext& ctx, const std::vector<Eigen::Vector3f>& points);
std::vector<Hypothesis> DistinctHypotheses(const std::vector<Hypothesis>& fitted, bool have_start,
                                           const RootSearchOptions& o);
std::vector<int> ChooseHypotheses(const std::vector<Hypothesis>& distinct, const FrameFitOptions& o,
                                  std::vector<bool>* used);
std::vector<Hypothesis> WideRootStarts(const FrameContext& ctx, const RootRanker& ranker,
                                       const std::vector<Hypothesis>& distinct);
bool SameHypothesis(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, const RootSearchOptions& o);

// --- frame_recovery.cpp: the poorly matched limbs refitted.
int RefitPoorLimbs(const FrameContext& ctx, const std::vector<bool>& in_trunk, const FrameFit& fit,
                   std::vector<Eigen::Isometry3d>* est, std::vector<SegmentFitSummary>* summaries);

}  // namespace fit_internal
}  // namespace hullcap
