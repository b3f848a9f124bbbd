// The surface of a hull as points with outward normals, for the template builder and ICP.
#pragma once

#include "carve/carve_result.h"

namespace hullcap {

// Surface voxels are occupied voxels with at least one empty (or outside-the-grid) face neighbour.
// The normal is minus the gradient of the occupancy smoothed by a Gaussian (sigma = 1 voxel, 5^3
// window; outside the grid counts as empty), so it points out of the body; where that gradient
// vanishes (a one-voxel sheet) the directions to the empty neighbours are used. Each point lies
// half a voxel out from its voxel's centre along the normal. Ordered by voxel index (deterministic).
SurfaceCloud ExtractSurface(const OccupancyGrid& occupancy);

}  // namespace hullcap
