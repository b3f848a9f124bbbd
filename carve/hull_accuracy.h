// A hull compared voxel for voxel with the true occupancy on the same grid (the simulator's
// sim::TrueOccupancy, or an analytic shape's).
#pragma once

#include "session/occupancy_io.h"

#include <cstdint>
#include <string>

namespace hullcap {

struct HullAccuracy {
  std::int64_t true_voxels = 0;     // occupied in the truth
  std::int64_t hull_voxels = 0;
  std::int64_t contained = 0;       // true voxels the hull kept
  std::int64_t missed = 0;          // true voxels the hull lost
  std::int64_t phantom = 0;         // hull voxels outside the truth (visual-hull excess)
  double contained_fraction = 0;    // contained / true_voxels (1 when the truth is empty)
  double phantom_volume_m3 = 0;
  double phantom_ratio = 0;         // phantom / true_voxels
  std::string Summary() const;
};

// Throws InputError when the grids differ (origin, voxel size or dims).
HullAccuracy CompareToTruth(const OccupancyGrid& hull, const OccupancyGrid& truth);

}  // namespace hullcap
