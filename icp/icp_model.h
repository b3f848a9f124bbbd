// The body template prepared for hierarchical ICP: per segment, its surface in the segment's own
// fixed frame, a subsample for model-to-data correspondences, a KD-tree for data-to-model look-ups
// and a bounding sphere. Built once from a BodyTemplate and never changed (an immutable model, shared
// read-only by every frame and thread).
#pragma once

#include "icp/coarse_rotations.h"
#include "icp/point_tree.h"
#include "skeleton/body_template.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <string>
#include <vector>

namespace hullcap {

struct IcpModelOptions {
  double sample_spacing = 0.02;  // metres: spacing of the model-to-data subsample per segment, > 0
  // metres: spacing of the subsample the articulated refinement pairs data points with (its
  // data-to-model pairs); 0 = every template point. The plane through a neighbour a few mm along the
  // surface is the same plane, so a sparser set answers as well, sooner. >= 0, below 1.
  double pairing_spacing = 0.007;
  int min_samples = 40;          // per segment: at least this many samples (or all points), >= 1
  // A template's hinge limits (elbow, knee: one axis) count from the limb held straight, as the
  // humanoid layout gives them (elbow -10 .. 160 degrees of flexion). A template built from a scan
  // with the elbows or knees bent has its neutral pose, angle 0, at that bend; with this on, each
  // hinge's limits are moved by the bend measured in the template (the hinge angle that lines the
  // bone up with its parent's), so a straight arm stays reachable however the scan was held.
  bool hinge_limits_from_straight = true;
  std::string Check() const;     // empty when valid, else a sentence naming the field
};

// The hinge angle (radians) at which joint j's bone continues its parent's bone, projected on the
// plane of its one axis; 0 when the neutral pose holds the limb straight. 0 for a joint that is
// not a hinge about X or Y or has no parent.
double StraightHingeAngle(const KinematicModel& model, int j);
// The model with every hinge's limits moved by StraightHingeAngle (IcpModelOptions::hinge_limits_from_straight).
KinematicModel WithHingeLimitsFromStraight(const KinematicModel& model);

struct SegmentSurface {
  std::vector<Eigen::Vector3f> points;   // the segment's template points in its fixed frame, metres
  std::vector<Eigen::Vector3f> normals;  // unit, same frame
  std::vector<int> samples;              // indices into points: the model-to-data subsample
  PointTree sample_tree;                 // over the samples' points (its indices are into samples)
  PointTree tree;                        // over points
  std::vector<int> pairing;              // indices into points: the refinement's data-to-model subset
  PointTree pairing_tree;                // over those points (its indices are into pairing)
  Eigen::Vector3f centre = Eigen::Vector3f::Zero();  // bounding sphere of points, fixed frame
  float radius = 0;                                  // metres
};

class IcpModel {
 public:
  // Throws InputError when the template fails BodyTemplate::Check() or the options are invalid.
  static IcpModel Prepare(const BodyTemplate& body, const IcpModelOptions& options = {});

  const KinematicModel& kinematics() const { return kinematics_; }
  const SegmentSurface& segment(int i) const { return segments_[i]; }
  int SegmentCount() const { return int(segments_.size()); }
  int SampleCount() const;  // model-to-data samples over all segments
  const Eigen::Vector3d& up() const { return up_; }
  // Centroid of the whole template surface in the neutral pose, world metres.
  const Eigen::Vector3d& neutral_centroid() const { return neutral_centroid_; }
  const IcpModelOptions& options() const { return options_; }
  // Forward kinematics of the neutral pose: world placement of every joint's frame.
  const std::vector<Eigen::Isometry3d>& neutral_world_from_joint() const { return neutral_world_; }
  // Joint j's coarse grid (CoarseRotations) when `spec` is the one computed at Prepare (the default
  // CoarseGridSpec), else null: the caller computes that grid itself.
  const std::vector<Eigen::Matrix3d>* PreparedCoarseRotations(int j, const CoarseGridSpec& spec) const {
    return spec == coarse_spec_ ? &coarse_rotations_[j] : nullptr;
  }

 private:
  KinematicModel kinematics_;
  std::vector<SegmentSurface> segments_;
  Eigen::Vector3d up_ = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d neutral_centroid_ = Eigen::Vector3d::Zero();
  IcpModelOptions options_;
  std::vector<Eigen::Isometry3d> neutral_world_;
  CoarseGridSpec coarse_spec_;
  std::vector<std::vector<Eigen::Matrix3d>> coarse_rotations_;  // per joint, for coarse_spec_
};

// Deterministic spatial subsample: one point per cube of edge `spacing` (the one closest to the
// cube's centre), in ascending index order.
std::vector<int> SubsampleBySpacing(const std::vector<Eigen::Vector3f>& points, double spacing);

}  // namespace hullcap
