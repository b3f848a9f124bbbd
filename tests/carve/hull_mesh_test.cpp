// The hull's mesh (carve/hull_mesh.h) where the hull meets the grid's edge: the padding that closes
// the surface lies partly outside the grid there, and the mesh must be the same closed surface as
// the one of the same hull in the grid's middle, only moved.
#include "carve/hull_mesh.h"

#include "carve/mesh_topology.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace hullcap {
namespace {

// A grid of 30 x 24 x 20 voxels of 1 cm with a box of voxels [lo, lo + size) occupied, plus a
// cross-shaped bump on its top (so the mesh is not symmetric).
OccupancyGrid BoxHull(const Eigen::Vector3i& lo, const Eigen::Vector3i& size) {
  OccupancyGrid o;
  o.grid.origin = Eigen::Vector3d(-0.15, -0.12, 0.0);
  o.grid.voxel_size = 0.01;
  o.grid.dims = Eigen::Vector3i(30, 24, 20);
  o.occupied.assign(std::size_t(o.grid.Count()), 0);
  for (int k = 0; k < size.z(); ++k)
    for (int j = 0; j < size.y(); ++j)
      for (int i = 0; i < size.x(); ++i) o.occupied[o.grid.Index(lo.x() + i, lo.y() + j, lo.z() + k)] = 1;
  const int top = lo.z() + size.z() - 1;
  for (int d = 0; d < 3; ++d) {
    o.occupied[o.grid.Index(lo.x() + 2 + d, lo.y() + 2, top)] = 0;
    o.occupied[o.grid.Index(lo.x() + 2, lo.y() + 2 + d, top)] = 0;
  }
  return o;
}

std::vector<Eigen::Vector3f> SortedVertices(const HullMesh& m, const Eigen::Vector3f& shift) {
  std::vector<Eigen::Vector3f> v;
  for (const Eigen::Vector3f& x : m.vertices) v.push_back(x - shift);
  // Rounded to 1e-5 m first: the two grids' origins differ, so the last bits of a vertex may.
  for (Eigen::Vector3f& x : v) x = (x * 1e5f).array().round().matrix() / 1e5f;
  std::sort(v.begin(), v.end(), [](const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
    return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
  });
  return v;
}

TEST(HullMesh, AHullAtTheGridsEdgeGivesTheSameClosedMeshAsInItsMiddle) {
  const Eigen::Vector3i size(9, 7, 6);
  for (int smoothing = 0; smoothing <= 4; ++smoothing) {
    const HullMesh middle = MeshHull(BoxHull(Eigen::Vector3i(10, 8, 7), size), smoothing);
    // At the low corner of every axis, then at the high corner of every axis.
    for (const Eigen::Vector3i& lo : {Eigen::Vector3i(0, 0, 0), Eigen::Vector3i(30 - 9, 24 - 7, 20 - 6)}) {
      const HullMesh edge = MeshHull(BoxHull(lo, size), smoothing);
      const MeshTopology t = AnalyseMesh(edge);
      EXPECT_TRUE(t.watertight()) << "smoothing " << smoothing << ", box at " << lo.transpose();
      EXPECT_EQ(t.components, 1);
      EXPECT_GT(t.volume_m3, 0);
      ASSERT_EQ(edge.vertices.size(), middle.vertices.size()) << "smoothing " << smoothing;
      ASSERT_EQ(edge.triangles.size(), middle.triangles.size());
      const Eigen::Vector3f shift = 0.01f * (lo - Eigen::Vector3i(10, 8, 7)).cast<float>();
      const auto a = SortedVertices(middle, Eigen::Vector3f::Zero()), b = SortedVertices(edge, shift);
      double worst = 0;
      for (std::size_t i = 0; i < a.size(); ++i) worst = std::max(worst, double((a[i] - b[i]).norm()));
      EXPECT_LT(worst, 2e-5) << "smoothing " << smoothing << ", box at " << lo.transpose();
    }
    // The enclosed volume: the box less the bump's five voxels, within what the default smoothing
    // rounds off its edges (more passes round a box this small further).
    const double voxels = size.prod() - 5;
    if (smoothing <= 1) {
      EXPECT_NEAR(AnalyseMesh(middle).volume_m3, voxels * 1e-6, 0.2 * voxels * 1e-6) << "smoothing " << smoothing;
    }
  }
}

TEST(HullMesh, TheCarversMeasuresAreTheTopologysFigures) {
  for (int smoothing : {0, 1, 3}) {
    const HullMesh m = MeshHull(BoxHull(Eigen::Vector3i(3, 5, 2), Eigen::Vector3i(12, 9, 8)), smoothing);
    const MeshTopology t = AnalyseMesh(m);
    const MeshMeasures q = MeasureMesh(m);
    EXPECT_EQ(q.area_m2, t.area_m2);
    EXPECT_EQ(q.volume_m3, t.volume_m3);
    EXPECT_GT(q.area_m2, 0);
  }
  EXPECT_EQ(MeasureMesh(HullMesh()).area_m2, 0);
}

TEST(HullMesh, AnEmptyHullHasNoMesh) {
  OccupancyGrid o = BoxHull(Eigen::Vector3i(10, 8, 7), Eigen::Vector3i(1, 1, 1));
  std::fill(o.occupied.begin(), o.occupied.end(), 0);
  const HullMesh m = MeshHull(o, 1);
  EXPECT_TRUE(m.vertices.empty());
  EXPECT_TRUE(m.triangles.empty());
}

}  // namespace
}  // namespace hullcap
