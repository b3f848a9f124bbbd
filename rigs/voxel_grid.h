// A regular voxel grid over a box of the world: the common geometry of the carver's occupancy and
// the simulator's true occupancy, so the two compare voxel for voxel.
//
// Voxel (i, j, k) is the cube [origin + (i,j,k)*voxel_size, origin + (i+1,j+1,k+1)*voxel_size);
// its centre is origin + ((i,j,k) + 0.5) * voxel_size. Linear index: i + dims.x * (j + dims.y * k).
#pragma once

#include "rigs/rig.h"

#include <cmath>
#include <cstdint>

namespace hullcap {

struct VoxelGrid {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  // min corner, world metres
  double voxel_size = 0.01;                          // edge length, metres
  Eigen::Vector3i dims = Eigen::Vector3i::Zero();    // voxels per axis

  // The grid covering a capture volume: origin at its min corner, dims rounded up.
  static VoxelGrid Over(const CaptureVolume& volume, double voxel_size) {
    VoxelGrid g;
    g.origin = volume.min;
    g.voxel_size = voxel_size;
    const Eigen::Vector3d n = volume.Size() / voxel_size;
    g.dims = Eigen::Vector3i(int(std::ceil(n.x() - 1e-9)), int(std::ceil(n.y() - 1e-9)), int(std::ceil(n.z() - 1e-9)));
    return g;
  }
  std::int64_t Count() const { return std::int64_t(dims.x()) * dims.y() * dims.z(); }
  std::int64_t Index(int i, int j, int k) const { return i + std::int64_t(dims.x()) * (j + std::int64_t(dims.y()) * k); }
  Eigen::Vector3d Centre(int i, int j, int k) const {
    return origin + voxel_size * Eigen::Vector3d(i + 0.5, j + 0.5, k + 0.5);
  }
  double VoxelVolume() const { return voxel_size * voxel_size * voxel_size; }
  bool Contains(int i, int j, int k) const {
    return i >= 0 && j >= 0 && k >= 0 && i < dims.x() && j < dims.y() && k < dims.z();
  }
};

}  // namespace hullcap
