#include "sim/closed_surface.h"
#include "sim/motion.h"
#include "sim/occupancy.h"
#include "sim_test_support.h"

#include <gtest/gtest.h>

#include <random>

namespace hullcap::sim {
namespace {

using testing::AveragePerformer;

VoxelGrid BoxAround(const TriangleMesh& m, double voxel) {
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(1e9f), hi = Eigen::Vector3f::Constant(-1e9f);
  for (const auto& v : m.vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  CaptureVolume box;
  box.min = lo.cast<double>() - Eigen::Vector3d::Constant(0.02);
  box.max = hi.cast<double>() + Eigen::Vector3d::Constant(0.02);
  return VoxelGrid::Over(box, voxel);
}

TEST(TrueOccupancy, AgreesWithBruteForceWindingNumbers) {
  const Performer& p = AveragePerformer();
  for (Motion m : {Motion::kScanPose, Motion::kArmAgainstTorso, Motion::kSquatLift}) {
    const TriangleMesh mesh = p.PosedMesh(MotionPose(m, p, DefaultFrameCount(m) - 1));
    const VoxelGrid grid = BoxAround(mesh, 0.01);
    const std::vector<std::uint8_t> occ = TrueOccupancy(mesh, grid);
    // Sample voxels, half of them next to the surface where mistakes would show.
    std::mt19937 rng(11);
    int checked = 0;
    for (int n = 0; n < 600; ++n) {
      int i, j, k;
      if (n % 2) {
        const auto& v = mesh.vertices[rng() % mesh.vertices.size()];
        const Eigen::Vector3d f = (v.cast<double>() - grid.origin) / grid.voxel_size;
        i = int(f.x()) + int(rng() % 3) - 1, j = int(f.y()) + int(rng() % 3) - 1, k = int(f.z()) + int(rng() % 3) - 1;
        if (!grid.Contains(i, j, k)) continue;
      } else {
        i = int(rng() % grid.dims.x()), j = int(rng() % grid.dims.y()), k = int(rng() % grid.dims.z());
      }
      const double w = testing::WindingNumber(mesh, grid.Centre(i, j, k));
      if (std::abs(w - std::round(w)) > 0.1) continue;  // within a hair of the skin: undecidable here
      ++checked;
      EXPECT_EQ(occ[grid.Index(i, j, k)], w > 0.5 ? 1 : 0) << MotionName(m) << " voxel " << i << "," << j << "," << k
                                                          << " winding " << w;
    }
    EXPECT_GT(checked, 500);
  }
}

TEST(TrueOccupancy, VolumeMatchesTheMeshVolume) {
  const Performer& p = AveragePerformer();
  for (Motion m : {Motion::kScanPose, Motion::kGestures}) {
    const TriangleMesh mesh = p.PosedMesh(MotionPose(m, p, 50));
    const VoxelGrid grid = BoxAround(mesh, 0.008);
    const std::vector<std::uint8_t> occ = TrueOccupancy(mesh, grid);
    std::int64_t n = 0;
    for (std::uint8_t o : occ) n += o;
    EXPECT_NEAR(n * grid.VoxelVolume() / SignedVolume(mesh), 1.0, 0.02) << MotionName(m);
  }
}

TEST(TrueOccupancy, ExactOnACubeWhoseFacesCrossVoxelCentres) {
  // An axis-aligned cube whose faces pass exactly through voxel centres: the tie rules must count
  // each row of centres consistently (no leaks, no holes).
  TriangleMesh cube;
  const float a = 2.5f / 16, b = 10.5f / 16;  // exactly on voxel centres (k + 0.5) / 16
  for (int c = 0; c < 8; ++c) cube.vertices.emplace_back(c & 1 ? b : a, c & 2 ? b : a, c & 4 ? b : a);
  const int f[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : f) {
    cube.triangles.emplace_back(q[0], q[1], q[2]);
    cube.triangles.emplace_back(q[0], q[2], q[3]);
  }
  ASSERT_TRUE(CheckMesh(cube).Watertight());
  VoxelGrid g;
  g.voxel_size = 1.0 / 16;
  g.dims = Eigen::Vector3i(14, 14, 14);
  const std::vector<std::uint8_t> occ = TrueOccupancy(cube, g);
  std::int64_t n = 0;
  for (int k = 0; k < 14; ++k)
    for (int j = 0; j < 14; ++j)
      for (int i = 0; i < 14; ++i) {
        const std::uint8_t o = occ[g.Index(i, j, k)];
        n += o;
        // Strictly inside: all three coordinates in (a, b); on a face the outcome is one consistent side.
        const Eigen::Vector3d c = g.Centre(i, j, k);
        const bool strictly = (c.array() > a + 1e-4).all() && (c.array() < b - 1e-4).all();
        const bool outside = (c.array() < a - 1e-4).any() || (c.array() > b + 1e-4).any();
        if (strictly) EXPECT_EQ(o, 1);
        if (outside) EXPECT_EQ(o, 0);
      }
  // Half-open by the tie rules: each axis counts one of its two boundary planes of centres.
  EXPECT_EQ(n, 8 * 8 * 8);
}

}  // namespace
}  // namespace hullcap::sim
