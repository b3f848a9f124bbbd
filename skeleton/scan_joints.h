// Joint centres of the scan pose from the frontal silhouette's features and the body's own depth
// (hierarchical-ICP paper, section 2.2: "2D joint positions ... derived from the detected feature
// points using certain ratios ... extended to their real 3D positions").
//
// Where the paper uses ratios alone, the limbs are measured: each limb's centreline is the chain
// of centroids of its horizontal slices (the voxels of the limb's run in each row of the frontal
// view, over the whole depth), so joints on it have the limb's own depth. Lines fitted to the
// upper arm, thigh and shin carry the shoulder, hip and ankle centres, which lie inside the body
// where no slice isolates them. Ratios (Winter's segment lengths as fractions of standing height H)
// place what no outline shows: heights of the shoulder, head and neck joints below the head top,
// the spinal joints between pelvis and neck, the elbow along the arm, the wrist back from the hand
// tip, the knee between hip and ankle. The hip centres lie above the crotch by a fraction of the
// pelvis's half width. docs/template_builder.md lists every ratio.
#pragma once

#include "skeleton/humanoid.h"
#include "skeleton/scan_view.h"
#include "skeleton/silhouette_features.h"

#include <Eigen/Core>

#include <array>
#include <string>
#include <vector>

namespace hullcap {

// Ratios: fractions of standing height H unless stated.
struct ScanJointRatios {
  double shoulder_below_top = 0.190;   // glenohumeral centres below the head top
  double head_joint_below_top = 0.110; // head-neck joint below the head top
  double neck_below_top = 0.175;       // base of the neck below the head top
  double spine_fraction = 0.169;       // lumbar joint: this fraction of the way from pelvis to neck base
  double chest_fraction = 0.475;       // thoracic joint
  double upper_arm = 0.189;            // shoulder to elbow, along the arm's centreline
  double hand = 0.100;                 // wrist to the hand's tip in the hull
  double hand_length = 0.108;          // wrist to the fingertip: the hand's bone (Winter)
  double hip_above_crotch_base = -0.016;  // hip centres above the crotch: this * H ...
  double hip_above_crotch_width = 1.17;   // ... plus this * the pelvis's half width (at 0.60 H)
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

struct ScanJoints {
  bool ok = false;
  std::string reason;
  // Canonical coordinates (l, d, z), metres, indexed by HumanoidJoint.
  std::array<Eigen::Vector3d, kHumanoidJointCount> joint;
  Eigen::Vector3d head_top = Eigen::Vector3d::Zero();
  std::array<Eigen::Vector3d, 2> hand_end, toe;  // side 0 = left, 1 = right
  std::array<LimbCentreline, 2> arm, leg;
  double height = 0;           // standing height H, metres
  double pelvis_half_width = 0;
  // The landmarks in world coordinates, for BuildHumanoidModel.
  HumanoidLandmarks world;
};

ScanJoints FindScanJoints(const CanonicalVolume& volume, const FrontalView& view, const SilhouetteFeatures& features,
                          const ScanJointRatios& ratios = {});

}  // namespace hullcap
