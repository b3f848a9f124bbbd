// Occupancy grid files "hullcap-occupancy/1" (docs/formats.md): the carver's hulls and the
// simulator's true occupancy share this format so they compare voxel for voxel.
#pragma once

#include "rigs/voxel_grid.h"

#include <cstdint>
#include <string>
#include <vector>

namespace hullcap {

struct OccupancyGrid {
  VoxelGrid grid;
  std::vector<std::uint8_t> occupied;  // grid.Count() bytes, 1 = occupied, indexed as VoxelGrid::Index
  std::int64_t OccupiedCount() const;
  // The occupied voxels' index box (inclusive); false, with *lo > *hi, when none is occupied.
  bool OccupiedBounds(Eigen::Vector3i* lo, Eigen::Vector3i* hi) const;
};

// Binary file: the line "hullcap-occupancy/1\n", one line of JSON header
// {"origin":[x,y,z],"voxel_size":s,"dims":[nx,ny,nz],"encoding":"rle32","occupied":n}\n,
// then little-endian uint32 run lengths alternating empty/occupied, starting with empty.
// Written atomically. Throws InputError naming the file on failure.
void SaveOccupancy(const OccupancyGrid& occupancy, const std::string& path);
OccupancyGrid LoadOccupancy(const std::string& path);
// The same from the file's bytes; `source` names the origin in error messages.
OccupancyGrid ParseOccupancy(const std::string& data, const std::string& source);

}  // namespace hullcap
