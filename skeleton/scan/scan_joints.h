// Joint centres of the scan pose from the frontal silhouette's features and the body's own depth
// (hierarchical-ICP paper, section 2.2: "2D joint positions ... derived from the detected feature
// points using certain ratios ... extended to their real 3D positions").
//
// Where the paper uses ratios alone, the limbs are measured. An arm is its own voxels in 3D, whose
// geodesic centreline (limb_axis.h) runs from the shoulder to the hand tip whatever the forearm's
// direction: the elbow is at its bend, a straight arm is split by the mean shares of its own
// length, the shoulder centre is where the upper arm's axis passes nearest the joints' height and
// half separation. A leg's centreline is the chain of centroids of its horizontal slices (the voxels
// of its frontal run in each row, over the whole depth); lines fitted to the thigh and shin carry
// the hip's depth and the ankle. Ratios (Winter's segment lengths as fractions of standing height H)
// place what no outline shows: heights of the shoulder, head and neck joints below the head top, the
// spinal joints between pelvis and neck, the knee between hip and ankle. The hip centres lie above
// the crotch by a fraction of the pelvis's half width and apart by a share of its breadth.
// docs/template_builder.md lists every ratio.
#pragma once

#include "skeleton/humanoid.h"
#include "skeleton/scan/limb_axis.h"
#include "skeleton/scan/scan_view.h"
#include "skeleton/scan/silhouette_features.h"

#include <Eigen/Core>

#include <array>
#include <string>
#include <vector>

namespace hullcap {

// Ratios: fractions of standing height H unless stated.
struct ScanJointRatios {
  double shoulder_below_top = 0.190;   // glenohumeral centres below the head top
  // ... and each this far from the midline: half the shoulder joints' separation (adults: biacromial
  // breadth 0.225-0.237 H in ANSUR II, the joint centres ~2 cm inside each acromion: ~0.105 H).
  double shoulder_half_separation = 0.105;
  double head_joint_below_top = 0.110; // head-neck joint below the head top
  double neck_below_top = 0.175;       // base of the neck below the head top
  double spine_fraction = 0.169;       // lumbar joint: this fraction of the way from pelvis to neck base
  double chest_fraction = 0.475;       // thoracic joint
  // A straight arm, shoulder centre to the hull's hand tip, is split in these shares (Winter's mean
  // upper arm 0.186 H, forearm 0.146 H, and the hand in the hull ~0.100 H: the hull's mitten ends
  // short of the fingertip).
  double upper_arm_fraction = 0.186, forearm_fraction = 0.146, hand_fraction = 0.100;
  double hand_length = 0.108;          // wrist to the fingertip: the hand's bone (Winter)
  // The arm's 3D axis: bands of its geodesic centreline (metres); the first and last stretches left
  // out of the line fits (the shoulder's cap, the hand's tip); a bend counts from bend_min_deg and
  // fully from bend_full_deg (straight-arm proportions blended in between); the corner of a bent
  // joint left out of both lines (metres along the centreline).
  double axis_band = 0.01, axis_skip_root = 0.04, axis_skip_tip = 0.02;
  double bend_min_deg = 12, bend_full_deg = 25, bend_exclude = 0.03;
  double hip_above_crotch_base = -0.016;  // hip centres above the crotch: this * H ...
  double hip_above_crotch_width = 1.17;   // ... plus this * the pelvis's half width (at 0.60 H)
  // Hip joint centres apart: this fraction of the pelvis's half breadth (at 0.60 H) each side of its
  // middle. Harrington et al. (2007): 0.33 x the inter-ASIS breadth + 7.3 mm from the midline,
  // with adult inter-ASIS breadths ~1.5 x the skin's half breadth there: ~0.54.
  double hip_half_separation = 0.54;
  double knee_fraction = 0.497;        // knee: this fraction of the way from hip to ankle ...
  double knee_search = 0.04;           // ... refined to the widest slice within +- this of it
  double ankle_height = 0.0425;        // ankle centres above the floor
  // Depth offsets of the spinal joints behind the centre of their torso slice (the spine is
  // posterior), fractions of H.
  double spine_back = 0.008, chest_back = 0.005, neck_back = 0.0145, head_back = 0.0095;
  std::string Check() const;
};

struct LimbCentreline {
  std::vector<Eigen::Vector3d> points;  // canonical (l, d, z), proximal to distal, one per row
  std::vector<double> area;             // slice area, m^2
};

// An arm's 3D measurement: the geodesic axis and its bend at the elbow.
struct ArmAxis {
  LimbAxis axis;
  LimbBend bend;
  double bent_weight = 0;  // 0 = split as a straight arm, 1 = the elbow at the bend
};

struct ScanJoints {
  bool ok = false;
  std::string reason;
  // Canonical coordinates (l, d, z), metres, indexed by HumanoidJoint.
  std::array<Eigen::Vector3d, kHumanoidJointCount> joint;
  Eigen::Vector3d head_top = Eigen::Vector3d::Zero();
  std::array<Eigen::Vector3d, 2> hand_end, toe;  // side 0 = left, 1 = right
  std::array<LimbCentreline, 2> leg;
  std::array<ArmAxis, 2> arm_axis;
  double height = 0;           // standing height H, metres
  double pelvis_half_width = 0;
  double pelvis_centre_l = 0;  // canonical l of the pelvis's middle at 0.60 H
  // The landmarks in world coordinates, for BuildHumanoidModel.
  HumanoidLandmarks world;
};

ScanJoints FindScanJoints(const CanonicalVolume& volume, const FrontalView& view, const SilhouetteFeatures& features,
                          const ScanJointRatios& ratios = {});

}  // namespace hullcap
