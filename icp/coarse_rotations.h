// The coarse grid of motion rotations a joint may take: the starts a segment's rotation-only ICP
// is tried from when its neutral rotation does not fit (hierarchical_icp.h). The bone is pointed
// along a Fibonacci sphere of directions (no twist), each kept when the joint's DOFs reach it within
// its limits; a hinge is also swept over its range, and keeps every direction. The grid depends on
// the model and the spec only, so IcpModel computes it once for the default spec.
#pragma once

#include "skeleton/kinematic_model.h"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace hullcap {

struct CoarseGridSpec {
  int directions = 48;                // bone directions over the sphere, >= 4
  double hinge_step_degrees = 15;     // a hinge's sweep step, > 0
  double limit_margin_degrees = 5;    // a direction may lie this far beyond the joint limits, >= 0
  bool operator==(const CoarseGridSpec& o) const {
    return directions == o.directions && hinge_step_degrees == o.hinge_step_degrees &&
           limit_margin_degrees == o.limit_margin_degrees;
  }
  bool operator!=(const CoarseGridSpec& o) const { return !(*this == o); }
};

// Joint j's grid, hinge sweep first (from the lower limit up), then the directions in sphere order.
std::vector<Eigen::Matrix3d> CoarseRotations(const KinematicModel& km, int j, const CoarseGridSpec& spec);

}  // namespace hullcap
