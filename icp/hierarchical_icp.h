// Hierarchical rotation-only ICP: the pose of a body template in one frame's hull ("Hierarchical 3D
// Pose Estimation for Articulated Human Body Models from a Sequence of Volume Data", section 3.2;
// docs/icp.md).
//
//  1. The root (lower torso) is fitted with free 6-DOF ICP, from several orientations about the
//     vertical (or from a given start pose), each start alone and also by way of the rigid trunk
//     (lower torso, abdomen, chest); the best few hypotheses are carried on.
//  2. Every other segment, parents before children, is fitted by ICP that only rotates it about its
//     joint centre, which the parent's fit has fixed. Data points a fitted segment explains are
//     removed before the segments after it are fitted, so a child never lands on its parent's points.
//     Each segment starts from its neutral rotation and the best of a coarse grid of rotations its
//     DOFs allow; one that still matches poorly is retried from more of the grid.
//  3. An articulated refinement moves all joints together against the same data (not in the paper;
//     articulated_refinement.h), removing the error the hierarchy passes down its chains.
//  4. Surplus DOFs shift to the parents (elbow to shoulder, knee to hip) and joint limits are
//     enforced (dof_shifting.h).
//  5. The result carries the pose, the fit's residual, inlier ratio, per-segment figures and a status:
//     ok, poor (flagged, with a reason) or failed (no usable pose, with a reason).
//
// FitFrame is a pure function of (model, frame points, options, optional start pose): frames are
// independent and may be solved in parallel or on other machines. By default each frame is solved
// from the template alone (no drift); a start pose (the previous frame's) is optional.
#pragma once

#include "icp/articulated_refinement.h"
#include "icp/dof_shifting.h"
#include "icp/fit_workspace.h"
#include "icp/icp_model.h"
#include "icp/segment_icp.h"
#include "skeleton/body_pose.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <string>
#include <vector>

namespace hullcap {

// How the root starts are ranked and which placements count as one hypothesis (FitFrame's steps
// "rank the root starts" and "choose the hypotheses").
struct RootSearchOptions {
  // The short ICP that ranks every root start uses at most this many model samples and data points
  // per iteration (the full root fit of a hypothesis carried on uses FrameFitOptions::root's). >= 1.
  int ranking_max_samples = 80;
  int ranking_max_data_points = 150;
  // A start's rank adds the share of the template's other segments, hanging from the fitted root in
  // the neutral pose, with a data point within coarse_gate * body_gate_scale whose normal agrees to
  // at least body_normal_min_dot. body_gate_scale > 0; body_normal_min_dot in [-1, 1].
  double body_gate_scale = 2;
  double body_normal_min_dot = 0.0;
  // With a start pose, the hypothesis grown from it leads unless the best scores more than this above
  // it (scores: inlier ratios summed, about 0..2). >= 0; 0 = the best always leads.
  double start_pose_margin = 0.05;
  // Two root placements closer than same_distance (metres, > 0) and turned less than
  // same_angle_degrees (in (0, 180]) from each other are one hypothesis.
  double same_distance = 0.03;
  double same_angle_degrees = 10;
  // The hypotheses after the best are preferably turned more than this about the vertical from every
  // one chosen before (a body seen from behind looks much like one seen from the front). In [0, 180].
  double turned_yaw_degrees = 90;
  std::string Check() const;  // empty when valid, else a sentence naming the field
};

// The root search's last resort, for a frame still poor after every root orientation: starts lower,
// further back and pitched forward (a deep squat lowers the pelvis, pushes it back and tips it).
struct RecoveryOptions {
  // The best `wide_bases` root hypotheses (in ranked order) each give a start for every combination
  // of drop (metres down), back (metres against the root's forward X, level) and pitch (degrees
  // forward about the root's Y); each is ranked like the first starts. >= 0.
  int wide_bases = 3;
  std::vector<double> wide_drops = {0.15, 0.3};         // each in [0, 2]
  std::vector<double> wide_backs = {0.0, 0.12};         // each in [0, 1]
  std::vector<double> wide_pitches_degrees = {35, 70};  // each in [-180, 180]
  int wide_solved = 3;  // the best ranked of those get the whole hierarchy and refinement, >= 0
  // Before them, the root hypotheses not yet solved get the whole hierarchy, best ranked first: at
  // most this many (-1: all of them, >= -1). 4 kept every figure of the tune part at a third less
  // time on its slowest clips, but on the held-out part it lost 10 ok frames of 18 sessions for 4
  // to 26 % less time (docs/icp.md), so all are solved unless time matters more.
  int other_solved = -1;
  std::string Check() const;  // empty when valid, else a sentence naming the field
};

struct FrameFitOptions {
  // 6-DOF root fit: a wider first gate, because the template starts only roughly placed.
  IcpSchedule root = [] {
    IcpSchedule s;
    s.start_distance = 0.2;
    s.max_iterations = 40;
    return s;
  }();
  // Rotation-only fits: coarse enough to be quick, the refinement below brings the precision.
  IcpSchedule segment = [] {
    IcpSchedule s;
    s.shrink = 0.7;
    s.end_distance = 0.03;
    s.max_iterations = 10;
    s.max_samples = 60;
    s.max_data_points = 80;
    s.converged_angle = 5e-4;
    return s;
  }();
  // The full root fit of each hypothesis carried on goes on from its ranked placement with root's
  // first gate and also with this narrower one (metres, > 0; >= root.start_distance: not tried);
  // when the two part, both get the hierarchy and the better match of the whole body is kept. A
  // wide gate alone let a pelvis merged with the thighs and belly (a crouch) slide off.
  double root_refit_start_distance = 0.05;
  int root_yaw_candidates = 8;   // root starting orientations about the vertical (360 / n apart), >= 1
  int root_ranking_iterations = 10;  // ICP iterations per root start to rank the starts, >= 1
  // Each root start is ranked twice: fitted as the root alone, and fitted first as the trunk (the
  // root and this many joints above it, rigid in the neutral pose) and then as the root alone.
  // >= 0; 0 = the root alone (as in the paper).
  int root_trunk_segments = 2;
  // Root fits carried through the whole hierarchy (the best, then ones turned more than
  // root_search.turned_yaw_degrees from it);
  // the best of them is refined. >= 1; more are tried on recovery.
  int root_hypotheses = 2;
  // ... but when the first of them fits ok with every segment matching at least this share of its
  // samples, the others are not solved (they are on recovery, if the fit turns poor). In [0, 1];
  // 1 = always solve them all.
  double accept_segment_ratio = 0.65;
  // Tracking (a start pose given): the start pose's root is ranked and solved alone first, and the
  // other root starts are ranked and solved only when that fit is not confident (accept_segment_ratio,
  // above). The full search would have led with the same hypothesis on such a frame unless another
  // start ranked clearly better (root_search.start_pose_margin) and then only solved it. Off by
  // default: on a held-out jump it kept a wrong arm that the full search mended (docs/icp.md);
  // the live studio turns it on for its frame rate.
  bool start_pose_first = false;
  double data_spacing = 0.02;    // metres: the hull's points are thinned to this spacing before fitting, > 0
  double claim_distance = 0.02;  // metres: a data point within this of a fitted segment is explained by it, > 0
  double claim_normal_dot = 0.0; // ... if the normals agree this much, in [-1, 1]
  // Each segment's ICP starts from the start pose's rotation (if given) and the neutral one; when the
  // best of those matches less than coarse_accept_ratio of its samples, also from the best
  // `coarse_starts` rotations of a coarse grid (coarse_rotations.h: hinge angles every
  // coarse_hinge_step_degrees; the bone along `coarse_directions` directions within the limits),
  // scored by the share of samples within coarse_gate of data.
  int coarse_starts = 2;           // >= 0; 0 = neutral (and start pose) only, as in the paper
  double coarse_accept_ratio = 0.85;  // in [0, 1]; 1 = always try the grid
  int coarse_directions = 48;      // >= 4
  double coarse_gate = 0.03;       // metres, > 0
  double coarse_hinge_step_degrees = 15;   // a hinge's grid sweeps its range in this step, > 0
  double coarse_limit_margin_degrees = 5;  // a grid direction may lie this far beyond the limits, >= 0
  // A grid start turned less than this from a start already tried is skipped. In [0, 180].
  double coarse_min_separation_degrees = 20;
  // The quick score of a placement (the grid's, and the rest of the body's when ranking root
  // starts) looks at about this many samples per segment (evenly strided). >= 1.
  int quick_score_samples = 40;
  // A segment whose inlier ratio stays below segment_retry_ratio after its fit is retried from
  // `segment_retry_starts` more grid starts.
  double segment_retry_ratio = 0.6;  // in [0, 1]; 0 = never retry
  int segment_retry_starts = 3;      // >= 0
  // Frame status: poor below poor_inlier_ratio (flagged), failed below failed_inlier_ratio.
  double poor_inlier_ratio = 0.7;    // in [0, 1]
  double failed_inlier_ratio = 0.35; // in [0, poor_inlier_ratio]
  double segment_poor_ratio = 0.5;   // a segment matching less than this flags the frame poor, in [0, 1]
  double inlier_distance = 0.02;     // metres: model point within this of the data (normals agreeing) = inlier
  int min_data_points = 200;         // fewer surface points than this: failed
  // When the fit is poor: if the trunk (root and the segments above it) matched at least
  // accept_segment_ratio, each poorly matched limb chain is refitted from the best
  // `limb_recovery_starts` rotations of its first joint's coarse grid, the rest of the body held. The
  // root is searched again (every other root orientation, then lower and pitched-forward starts)
  // when the frame is still poor, unless limb_recovery_only (then only when the trunk did not match
  // or no limb was to blame: cheaper, for a live studio; on the tune part it kept fewer frames ok).
  bool recover = true;
  int limb_recovery_starts = 6;  // >= 0; 0 = no limb recovery (the root search on every poor frame)
  bool limb_recovery_only = false;
  RootSearchOptions root_search;  // ranking the root starts, telling hypotheses apart
  RecoveryOptions recovery;       // the wide root starts of the last recovery step
  RefineOptions refine;  // articulated refinement after the hierarchy (iterations = 0: the paper alone)
  DofShiftOptions dof;
  std::string Check() const;  // empty when valid, else a sentence naming the field
  // The coarse grid these options ask for (IcpModel has the default one prepared).
  CoarseGridSpec CoarseGrid() const;
};

enum class FitStatus { kOk, kPoor, kFailed };
const char* ToString(FitStatus status);  // "ok", "poor", "failed"

struct SegmentFitSummary {
  int samples = 0;          // model samples of the segment
  int inliers = 0;          // in the final pose, against all data
  double inlier_ratio = 0;
  double rms = 0;           // metres, point-to-plane of the inliers
  int iterations = 0;       // of the segment's ICP (its chosen start)
  bool converged = false;
  int retries = 0;          // extra starting rotations tried
};

struct FrameFit {
  FitStatus status = FitStatus::kFailed;
  std::string reason;                       // a sentence when status != kOk
  BodyPose pose;                            // within the joint limits, each joint's own DOFs
  std::vector<Eigen::Isometry3d> world_from_joint;  // forward kinematics of pose
  double residual_rms = 0;                  // metres: point-to-plane RMS of all inliers
  double inlier_ratio = 0;                  // model samples with a hull point within inlier_distance
  double data_explained = 0;                // (thinned) hull points within inlier_distance of the posed model
  std::vector<SegmentFitSummary> segments;  // per joint
  int root_candidates = 0;                  // root starting orientations fitted
  int hypotheses = 0;                       // full hierarchies solved
  bool recovered = false;                   // the answer came from the recovery path
  bool from_start_pose = false;             // the answer grew from the given start pose
  RefineResult refine;                      // of the chosen hypothesis
  DofShiftReport dof;
  double seconds = 0;
  std::string Summary() const;              // one line
};

// points/normals: the frame's hull surface (world metres, unit outward normals), same length.
// start: optional pose to start from (e.g. the previous frame's); null = from the template alone.
// Throws InputError for invalid options or mismatched arrays; a bad frame is a status, not a throw.
FrameFit FitFrame(const IcpModel& model, const std::vector<Eigen::Vector3f>& points,
                  const std::vector<Eigen::Vector3f>& normals, const FrameFitOptions& options,
                  const BodyPose* start = nullptr);
// The same with the caller's workspace (one per thread; its buffers are reused from frame to frame).
// The result does not depend on the workspace or on what it held before.
FrameFit FitFrame(const IcpModel& model, const std::vector<Eigen::Vector3f>& points,
                  const std::vector<Eigen::Vector3f>& normals, const FrameFitOptions& options,
                  const BodyPose* start, FitWorkspace* workspace);

}  // namespace hullcap
