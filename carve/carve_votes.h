// The raw output of a carver: the occupancy and, per camera, how many kept voxels it voted against.
// Both carvers (dense_carver.h, octree_carver.h) produce exactly the same CarveVotes for the same
// input: they share the voxel rule of SilhouetteView.
#pragma once

#include "carve/silhouette_view.h"
#include "session/occupancy_io.h"

#include <cstdint>
#include <vector>

namespace hullcap {

// Which voxels survive: at most max_rejections "reject" votes and at least min_views cameras seeing it.
struct CarveRule {
  int max_rejections = 0;
  int min_views = 2;
};

struct CarveVotes {
  OccupancyGrid occupancy;
  std::vector<std::int64_t> votes_against;  // per view: kept voxels whose centre it rejected
  std::int64_t occupied = 0;                 // kept voxels
  Eigen::Vector3i lo{0, 0, 0}, hi{-1, -1, -1};  // inclusive voxel-index box of the kept voxels (hi < lo: none)
};

}  // namespace hullcap
