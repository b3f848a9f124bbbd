#include "carve/hull_accuracy.h"

#include "common/input_error.h"

#include <cstdint>
#include <cstdio>
#include <cstring>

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
  const std::uint8_t* hv = hull.occupied.data();
  const std::uint8_t* tv = truth.occupied.data();
  const std::size_t n = hull.occupied.size();
  const auto count = [&](std::size_t i) {
    const bool h = hv[i] != 0, t = tv[i] != 0;
    r.true_voxels += t;
    r.hull_voxels += h;
    r.contained += h && t;
    r.phantom += h && !t;
  };
  // Eight voxels at a time past the empty space that fills most of the volume in both grids.
  std::size_t i = 0;
  for (; i + 8 <= n; i += 8) {
    std::uint64_t h8, t8;
    std::memcpy(&h8, hv + i, 8);
    std::memcpy(&t8, tv + i, 8);
    if ((h8 | t8) == 0) continue;
    for (std::size_t k = i; k < i + 8; ++k) count(k);
  }
  for (; i < n; ++i) count(i);
  r.missed = r.true_voxels - r.contained;
  r.contained_fraction = r.true_voxels ? double(r.contained) / double(r.true_voxels) : 1.0;
  r.phantom_volume_m3 = double(r.phantom) * a.VoxelVolume();
  r.phantom_ratio = r.true_voxels ? double(r.phantom) / double(r.true_voxels) : 0.0;
  return r;
}

}  // namespace hullcap
