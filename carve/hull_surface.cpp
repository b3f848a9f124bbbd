#include "carve/hull_surface.h"

#include <tbb/parallel_for.h>

#include <cmath>

namespace hullcap {

SurfaceCloud ExtractSurface(const OccupancyGrid& occupancy) {
  const VoxelGrid& g = occupancy.grid;
  const int nx = g.dims.x(), ny = g.dims.y(), nz = g.dims.z();
  const std::uint8_t* occ = occupancy.occupied.data();
  auto at = [&](int i, int j, int k) -> int {
    return (i >= 0 && j >= 0 && k >= 0 && i < nx && j < ny && k < nz) ? occ[g.Index(i, j, k)] != 0 : 0;
  };
  constexpr int R = 2;
  float weight[2 * R + 1][2 * R + 1][2 * R + 1];
  for (int dz = -R; dz <= R; ++dz)
    for (int dy = -R; dy <= R; ++dy)
      for (int dx = -R; dx <= R; ++dx) weight[dz + R][dy + R][dx + R] = std::exp(-0.5f * float(dx * dx + dy * dy + dz * dz));
  // The window as index offsets and weighted steps, in the same order (the same sums) as above.
  constexpr int kWindow = (2 * R + 1) * (2 * R + 1) * (2 * R + 1);
  std::ptrdiff_t offset[kWindow];
  Eigen::Vector3f step[kWindow];
  for (int dz = -R, m = 0; dz <= R; ++dz)
    for (int dy = -R; dy <= R; ++dy)
      for (int dx = -R; dx <= R; ++dx, ++m) {
        offset[m] = dx + std::ptrdiff_t(nx) * (dy + std::ptrdiff_t(ny) * dz);
        step[m] = weight[dz + R][dy + R][dx + R] * Eigen::Vector3f(float(dx), float(dy), float(dz));
      }
  // Only the occupied voxels' box is scanned (a few per cent of the capture volume).
  Eigen::Vector3i lo, hi;
  if (!occupancy.OccupiedBounds(&lo, &hi)) return SurfaceCloud{};
  std::vector<SurfaceCloud> slices(static_cast<std::size_t>(hi.z() - lo.z() + 1));
  const float half = 0.5f * float(g.voxel_size);
  tbb::parallel_for(lo.z(), hi.z() + 1, [&](int k) {
    SurfaceCloud& out = slices[std::size_t(k - lo.z())];
    for (int j = lo.y(); j <= hi.y(); ++j) {
      const std::uint8_t* row = occ + g.Index(0, j, k);
      for (int i = lo.x(); i <= hi.x(); ++i) {
        if (!row[i]) continue;
        const int ex = (1 - at(i + 1, j, k)) - (1 - at(i - 1, j, k));
        const int ey = (1 - at(i, j + 1, k)) - (1 - at(i, j - 1, k));
        const int ez = (1 - at(i, j, k + 1)) - (1 - at(i, j, k - 1));
        const bool surface = !at(i + 1, j, k) || !at(i - 1, j, k) || !at(i, j + 1, k) || !at(i, j - 1, k) ||
                             !at(i, j, k + 1) || !at(i, j, k - 1);
        if (!surface) continue;
        Eigen::Vector3f grad = Eigen::Vector3f::Zero();
        const bool interior = i >= R && j >= R && k >= R && i + R < nx && j + R < ny && k + R < nz;
        if (interior) {
          const std::uint8_t* centre = occ + g.Index(i, j, k);
          for (int m = 0; m < kWindow; ++m)
            if (centre[offset[m]]) grad += step[m];
        } else {
          for (int dz = -R; dz <= R; ++dz)
            for (int dy = -R; dy <= R; ++dy)
              for (int dx = -R; dx <= R; ++dx)
                if (at(i + dx, j + dy, k + dz)) grad += weight[dz + R][dy + R][dx + R] * Eigen::Vector3f(float(dx), float(dy), float(dz));
        }
        Eigen::Vector3f n = -grad;
        if (n.squaredNorm() < 1e-6f) n = Eigen::Vector3f(float(ex), float(ey), float(ez));
        if (n.squaredNorm() < 1e-6f) n = Eigen::Vector3f::UnitZ();  // isolated voxel: any direction is outward
        n.normalize();
        const Eigen::Vector3f c = g.Centre(i, j, k).cast<float>();
        out.points.push_back(c + half * n);
        out.normals.push_back(n);
      }
    }
  });
  SurfaceCloud cloud;
  std::size_t total = 0;
  for (const SurfaceCloud& s : slices) total += s.size();
  cloud.points.reserve(total);
  cloud.normals.reserve(total);
  for (const SurfaceCloud& s : slices) {
    cloud.points.insert(cloud.points.end(), s.points.begin(), s.points.end());
    cloud.normals.insert(cloud.normals.end(), s.normals.begin(), s.normals.end());
  }
  return cloud;
}

}  // namespace hullcap
