// The simulated performer's proportions and shape: joint offsets from anthropometric segment
// ratios (Winter, "Biomechanics and Motor Control of Human Movement", after Drillis & Contini) and
// the skin as a smooth union of tapered, optionally flattened capsules ("pieces") per segment.
// Used by Performer to build its skin once; exposed for tests and documentation.
#pragma once

#include "sim/performer.h"

#include <Eigen/Core>

#include <array>
#include <vector>

namespace hullcap::sim {

// One shape primitive attached to a segment: the convex hull of two spheres (a round cone),
// squashed along `squash_axis` by `squash` (< 1 flattens, e.g. the torso front to back).
struct BodyPiece {
  SimSegment segment = SimSegment::kHips;
  Eigen::Vector3d a = Eigen::Vector3d::Zero();  // segment frame, metres
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  double ra = 0.05, rb = 0.05;                   // sphere radii at a and b, metres
  Eigen::Vector3d squash_axis = Eigen::Vector3d::UnitY();  // unit, segment frame
  double squash = 1.0;
  // Signed distance (approximate when squashed) of a point given in the segment frame.
  double Distance(const Eigen::Vector3d& p) const;
};

// Exact signed distance to the round cone spanned by spheres (a, ra) and (b, rb).
double RoundConeDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double ra,
                         double rb);
// Polynomial smooth minimum with blend radius k (metres): equals min(a, b) when |a - b| >= k.
double SmoothMin(double a, double b, double k);

struct BodyModel {
  // Segment origin in the parent's frame at rest (rest frames are the world axes, so these are
  // world offsets at rest); for kHips the pelvis centre at rest, feet on the floor.
  std::array<Eigen::Vector3d, kSimSegmentCount> offset;
  std::array<Eigen::Vector3d, kSimSegmentCount> end;  // distal bone end, segment frame
  Eigen::Vector3d head_centre = Eigen::Vector3d::Zero();  // head frame
  Eigen::Vector3d head_top = Eigen::Vector3d::Zero();     // head frame
  std::array<double, kSimSegmentCount> joint_blend{};    // skinning blend half-width at the segment's proximal joint, metres
  std::vector<BodyPiece> pieces;                          // in segment frames
  double blend = 0.02;                                    // smooth-union radius, metres
  double height = 1.75;                                   // standing height at rest, metres
};

// Proportions for the options: anthropometric ratios times height, girths scaled by build,
// everything varied by a few percent from the seed; the rest standing height is exactly
// options.height.
BodyModel MakeBodyModel(const PerformerOptions& options);

}  // namespace hullcap::sim
