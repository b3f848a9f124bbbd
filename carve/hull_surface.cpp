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
  std::vector<SurfaceCloud> slices(static_cast<std::size_t>(std::max(nz, 0)));
  const float half = 0.5f * float(g.voxel_size);
  tbb::parallel_for(0, nz, [&](int k) {
    SurfaceCloud& out = slices[std::size_t(k)];
    for (int j = 0; j < ny; ++j) {
      const std::uint8_t* row = occ + g.Index(0, j, k);
      for (int i = 0; i < nx; ++i) {
        if (!row[i]) continue;
        const int ex = (1 - at(i + 1, j, k)) - (1 - at(i - 1, j, k));
        const int ey = (1 - at(i, j + 1, k)) - (1 - at(i, j - 1, k));
        const int ez = (1 - at(i, j, k + 1)) - (1 - at(i, j, k - 1));
        const bool surface = !at(i + 1, j, k) || !at(i - 1, j, k) || !at(i, j + 1, k) || !at(i, j - 1, k) ||
                             !at(i, j, k + 1) || !at(i, j, k - 1);
        if (!surface) continue;
        Eigen::Vector3f grad = Eigen::Vector3f::Zero();
        const bool interior = i >= R && j >= R && k >= R && i + R < nx && j + R < ny && k + R < nz;
        for (int dz = -R; dz <= R; ++dz)
          for (int dy = -R; dy <= R; ++dy)
            for (int dx = -R; dx <= R; ++dx) {
              const int o = interior ? occ[g.Index(i + dx, j + dy, k + dz)] != 0 : at(i + dx, j + dy, k + dz);
              if (o) grad += weight[dz + R][dy + R][dx + R] * Eigen::Vector3f(float(dx), float(dy), float(dz));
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
