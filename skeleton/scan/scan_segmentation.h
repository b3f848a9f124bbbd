// Segmentation of the scan's surface into body parts (hierarchical-ICP paper, section 2.2, Fig. 4
// right): every surface point is given the joint (segment) it moves with.
//
// Two steps, as a body is cut at its joints:
//  1. Limb or trunk. Below the armpits the frontal view separates each arm from the torso by a gap,
//     so a point whose frontal pixel lies in an arm's run of its row belongs to that arm; above the
//     armpit the arm is what lies beyond the shoulder's cut plane (through the shoulder centre,
//     normal along the upper arm) and outside the armpit. Of the rest, what lies beyond a hip's cut
//     plane (through the hip centre, normal along the thigh) belongs to the nearer leg.
//  2. Along each chain, anatomical cut planes through the joint centres, normal to the distal bone,
//     split the chain: shoulder | elbow | wrist, hip | knee | ankle (the ankle's plane is normal to
//     the shin, so the foot is what lies below it), and up the trunk lumbar | thoracic | neck base |
//     head joint. The neck is only what lies above the neck's plane within the neck's width (the
//     shoulders' tops stay with the chest).
#pragma once

#include "skeleton/scan/scan_joints.h"
#include "skeleton/scan/scan_view.h"
#include "skeleton/scan/silhouette_features.h"

#include <Eigen/Core>

#include <vector>

namespace hullcap {

struct ScanSegmentationOptions {
  double arm_run_margin_px = 1.0;  // a point may project this many pixels outside its arm's run
  double neck_margin = 0.015;      // metres beside the neck's outline that still count as neck
};

// Joint index (HumanoidJoint) for each world point of the scan.
std::vector<int> SegmentScanPoints(const std::vector<Eigen::Vector3f>& world_points, const CanonicalVolume& volume,
                                   const FrontalView& view, const SilhouetteFeatures& features, const ScanJoints& joints,
                                   const ScanSegmentationOptions& options = {});

}  // namespace hullcap
