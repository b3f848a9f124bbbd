#include "carve/hull_accuracy.h"

#include "common/input_error.h"

#include <cstdio>

namespace hullcap {

std::string HullAccuracy::Summary() const {
  char buf[256];
  std::snprintf(buf, sizeof buf, "contains %.3f%% of %lld true voxels (%lld missed), phantom %lld voxels = %.2f L (%.1f%%)",
                100.0 * contained_fraction, (long long)true_voxels, (long long)missed, (long long)phantom,
                1000.0 * phantom_volume_m3, 100.0 * phantom_ratio);
  return buf;
}

HullAccuracy CompareToTruth(const OccupancyGrid& hull, const OccupancyGrid& truth) {
  const VoxelGrid &a = hull.grid, &b = truth.grid;
  if (a.dims != b.dims || std::abs(a.voxel_size - b.voxel_size) > 1e-9 || (a.origin - b.origin).norm() > 1e-9)
    throw InputError("the hull's grid and the true occupancy's grid differ (voxel size, origin or dimensions)");
  if (hull.occupied.size() != truth.occupied.size() || std::int64_t(hull.occupied.size()) != a.Count())
    throw InputError("occupancy sizes do not match their grid");
  HullAccuracy r;
  for (std::size_t i = 0; i < hull.occupied.size(); ++i) {
    const bool h = hull.occupied[i] != 0, t = truth.occupied[i] != 0;
    r.true_voxels += t;
    r.hull_voxels += h;
    r.contained += h && t;
    r.phantom += h && !t;
  }
  r.missed = r.true_voxels - r.contained;
  r.contained_fraction = r.true_voxels ? double(r.contained) / double(r.true_voxels) : 1.0;
  r.phantom_volume_m3 = double(r.phantom) * a.VoxelVolume();
  r.phantom_ratio = r.true_voxels ? double(r.phantom) / double(r.true_voxels) : 0.0;
  return r;
}

}  // namespace hullcap
