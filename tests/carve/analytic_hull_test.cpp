// Analytic shapes rendered to exact silhouettes carve to the expected hull: every voxel whose centre
// is inside the shape (deeper than the half-pixel quantisation of the silhouettes) is kept, no kept
// voxel lies farther outside than the visual hull's excess for 16 cameras, the mesh is watertight
// with the right area and volume, and normals point outward.
#include "carve/carve_frameset.h"
#include "carve/hull_accuracy.h"
#include "carve/mesh_topology.h"
#include "tests/carve/analytic_scene.h"

#include <gtest/gtest.h>

#include <cmath>

namespace hullcap {
namespace {

using testing::Primitive;
using testing::Shape;
constexpr double kPi = 3.14159265358979323846;

struct Case {
  const char* name;
  Shape shape;
  double volume_m3;  // analytic
  double area_m2;    // analytic
  double max_excess_m;  // allowed distance of a kept voxel centre outside the shape
  double max_phantom;   // allowed visual-hull excess volume, fraction of the true volume
  double max_mean_normal_deg;
};

Case MakeCase(int which) {
  Shape s;
  if (which == 0) {
    const double r = 0.3;
    s.parts.push_back(Primitive::Sphere({0.05, -0.1, 1.1}, r));
    return {"sphere", s, 4.0 / 3.0 * kPi * r * r * r, 4 * kPi * r * r, 0.02, 0.05, 10};
  }
  if (which == 1) {
    const Eigen::Vector3d h(0.25, 0.15, 0.4);
    s.parts.push_back(Primitive::Box({-0.1, 0.2, 0.9}, h));
    return {"box", s, 8 * h.prod(), 8 * (h.x() * h.y() + h.y() * h.z() + h.x() * h.z()), 0.04, 0.15, 15};
  }
  const double r = 0.12, len = 0.8;
  s.parts.push_back(Primitive::Capsule({-0.3, 0.0, 1.0}, {-0.3 + len * 0.6, len * 0.8 * 0.5, 1.0 + len * 0.8 * 0.866}, r));
  return {"capsule", s, kPi * r * r * len + 4.0 / 3.0 * kPi * r * r * r, 2 * kPi * r * len + 4 * kPi * r * r, 0.02, 0.05, 10};
}

class AnalyticHull : public ::testing::TestWithParam<int> {};

TEST_P(AnalyticHull, CarvesTheExpectedHull) {
  const Case cs = MakeCase(GetParam());
  const auto& cache = testing::RingRayCache(640, 480);
  const Rig& rig = cache.rig();
  CarveOptions opt;
  opt.voxel_size = 0.01;
  const CarveResult r = CarveFrameset(rig, cache.Render(cs.shape), opt);
  ASSERT_EQ(r.status, CarveStatus::kOk) << r.reason;
  const VoxelGrid& g = r.occupancy.grid;

  // Silhouettes sample the shape at pixel centres: a voxel centre inside the shape but within half
  // a pixel's footprint of its outline may fall on a background pixel. Tolerance: 0.71 px at the
  // farthest camera distance.
  double tol = 0;
  for (const Camera& c : rig.cameras)
    tol = std::max(tol, 0.71 * ((c.Centre() - rig.capture_volume.Centre()).norm() + 1.0) / c.fx());
  double deepest_lost = 0, farthest_kept = -1;
  std::int64_t lost = 0, inside = 0;
  for (int k = 0; k < g.dims.z(); ++k)
    for (int j = 0; j < g.dims.y(); ++j)
      for (int i = 0; i < g.dims.x(); ++i) {
        const Eigen::Vector3d p = g.Centre(i, j, k);
        const double d = cs.shape.SignedDistance(p);
        const bool kept = r.occupancy.occupied[g.Index(i, j, k)];
        if (d < 0) {
          ++inside;
          if (!kept) {
            ++lost;
            deepest_lost = std::max(deepest_lost, -d);
          }
        }
        if (kept) farthest_kept = std::max(farthest_kept, d);
      }
  const OccupancyGrid truth = testing::ShapeOccupancy(cs.shape, g);
  const HullAccuracy acc = CompareToTruth(r.occupancy, truth);
  CarveOptions unbiased = opt;
  unbiased.accept_threshold = 0.5;
  unbiased.mesh = unbiased.surface = false;
  std::printf("%s at threshold 0.5: %s\n", cs.name,
              CompareToTruth(CarveFrameset(rig, cache.Render(cs.shape), unbiased).occupancy, truth).Summary().c_str());
  std::printf("%s: %s; inside voxels lost %lld of %lld (deepest %.2f mm, tolerance %.2f mm); farthest kept voxel "
              "%.1f mm outside; volume %.2f L (mesh %.2f L, true %.2f L); mesh area %.4f m2 (true %.4f m2)\n",
              cs.name, acc.Summary().c_str(), (long long)lost, (long long)inside, 1000 * deepest_lost, 1000 * tol,
              1000 * farthest_kept, 1000 * r.volume_m3, 1000 * r.mesh_volume_m3, 1000 * cs.volume_m3, r.surface_area_m2,
              cs.area_m2);
  // Only voxel centres within the silhouettes' sampling tolerance of the surface may be lost.
  EXPECT_LE(deepest_lost, tol);
  EXPECT_GE(acc.contained_fraction, 0.995);
  EXPECT_LE(farthest_kept, cs.max_excess_m);
  EXPECT_LE(acc.phantom_ratio, cs.max_phantom);
  EXPECT_NEAR(r.mesh_volume_m3, r.volume_m3, 0.03 * r.volume_m3);
  EXPECT_NEAR(r.surface_area_m2, cs.area_m2, 0.08 * cs.area_m2);

  // Mesh: one closed, consistently oriented, outward-facing surface of sphere topology.
  const MeshTopology topo = AnalyseMesh(r.mesh);
  EXPECT_TRUE(topo.watertight()) << topo.boundary_edges << " boundary, " << topo.non_manifold_edges
                                 << " non-manifold, " << topo.misoriented_edges << " misoriented edges";
  EXPECT_EQ(topo.components, 1);
  EXPECT_EQ(topo.euler_characteristic, 2);
  EXPECT_EQ(topo.degenerate_triangles, 0);
  EXPECT_GT(topo.volume_m3, 0);
  // Every vertex lies near the shape's surface.
  double worst_vertex = 0;
  for (const Eigen::Vector3f& v : r.mesh.vertices)
    worst_vertex = std::max(worst_vertex, std::abs(cs.shape.SignedDistance(v.cast<double>())));
  EXPECT_LT(worst_vertex, cs.max_excess_m + opt.voxel_size);

  // Surface points: near the surface, normals outward (against the shape's true normal).
  ASSERT_GT(r.surface.size(), 1000u);
  double mean_cos = 0, worst_cos = 1;
  for (std::size_t i = 0; i < r.surface.size(); ++i) {
    const Eigen::Vector3d p = r.surface.points[i].cast<double>();
    const double e = 1e-4;
    Eigen::Vector3d grad;
    for (int a = 0; a < 3; ++a) {
      Eigen::Vector3d d = Eigen::Vector3d::Zero();
      d[a] = e;
      grad[a] = cs.shape.SignedDistance(p + d) - cs.shape.SignedDistance(p - d);
    }
    const double c = grad.normalized().dot(r.surface.normals[i].cast<double>());
    mean_cos += c;
    worst_cos = std::min(worst_cos, c);
    EXPECT_NEAR(r.surface.normals[i].norm(), 1.0f, 1e-4f);
  }
  mean_cos /= double(r.surface.size());
  std::printf("%s: %zu surface points, mean normal error %.1f deg, worst %.1f deg\n", cs.name, r.surface.size(),
              std::acos(std::min(1.0, mean_cos)) * 180 / kPi, std::acos(worst_cos) * 180 / kPi);
  EXPECT_GT(mean_cos, std::cos(cs.max_mean_normal_deg * kPi / 180));
  EXPECT_GT(worst_cos, 0.0) << "a normal points into the shape";
}

INSTANTIATE_TEST_SUITE_P(Shapes, AnalyticHull, ::testing::Values(0, 1, 2),
                         [](const ::testing::TestParamInfo<int>& i) { return std::string(MakeCase(i.param).name); });

TEST(AnalyticHull, VolumeIsRightAtEveryVoxelSize) {
  // The visual hull of a sphere from 16 cameras at 4, 2 and 1 cm voxels: within a few percent of the
  // true volume at every size, and never below it by more than the outline's sampling allows.
  const auto& cache = testing::RingRayCache(640, 480);
  Shape s;
  const double radius = 0.3;
  s.parts.push_back(Primitive::Sphere({0, 0, 1.1}, radius));
  const auto masks = cache.Render(s);
  const double truth = 4.0 / 3.0 * kPi * std::pow(radius, 3);
  for (double voxel : {0.04, 0.02, 0.01}) {
    CarveOptions opt;
    opt.voxel_size = voxel;
    opt.surface = false;
    const CarveResult r = CarveFrameset(cache.rig(), masks, opt);
    const double error = (r.volume_m3 - truth) / truth;
    std::printf("voxel %.0f mm: volume %.2f L (mesh %.2f L) vs %.2f L (%+.2f%%)\n", 1000 * voxel, 1000 * r.volume_m3,
                1000 * r.mesh_volume_m3, 1000 * truth, 100 * error);
    EXPECT_LT(std::abs(error), 0.05);
    EXPECT_NEAR(r.mesh_volume_m3, r.volume_m3, 0.04 * r.volume_m3);
  }
}

}  // namespace
}  // namespace hullcap
