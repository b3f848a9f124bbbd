// The body's true occupancy on a voxel grid: a voxel is occupied when its centre is inside the skin.
#pragma once

#include "rigs/voxel_grid.h"
#include "sim/performer.h"

#include <cstdint>
#include <vector>

namespace hullcap::sim {

// Dense occupancy (grid.Count() bytes, 1 = inside), indexed as VoxelGrid::Index.
std::vector<std::uint8_t> TrueOccupancy(const TriangleMesh& closed_mesh, const VoxelGrid& grid);

}  // namespace hullcap::sim
