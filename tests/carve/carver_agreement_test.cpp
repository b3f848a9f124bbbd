// The octree carver equals the dense reference voxel for voxel (and in its votes), for analytic
// scenes, strict and tolerant rules, unknown cameras and partial views.
#include "carve/dense_carver.h"
#include "carve/octree_carver.h"
#include "rigs/ring_rig.h"
#include "tests/carve/analytic_scene.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

namespace hullcap {
namespace {

using testing::Primitive;
using testing::Shape;

std::vector<SilhouetteView> Views(const Rig& rig, const std::vector<cv::Mat>& masks, float threshold = 0.2f) {
  std::vector<SilhouetteView> views;
  for (int c = 0; c < rig.CameraCount(); ++c)
    views.push_back(masks[c].empty() ? SilhouetteView(rig.cameras[c]) : SilhouetteView(rig.cameras[c], masks[c], threshold));
  return views;
}

void ExpectSame(const CarveVotes& a, const CarveVotes& b) {
  ASSERT_EQ(a.occupancy.occupied.size(), b.occupancy.occupied.size());
  std::int64_t differ = 0, occupied = 0;
  for (std::size_t i = 0; i < a.occupancy.occupied.size(); ++i) {
    differ += a.occupancy.occupied[i] != b.occupancy.occupied[i];
    occupied += a.occupancy.occupied[i];
  }
  EXPECT_EQ(differ, 0) << "of " << occupied << " occupied voxels";
  EXPECT_GT(occupied, 0);
  EXPECT_EQ(a.votes_against, b.votes_against);
}

TEST(CarverAgreement, StickFigureStrictAndTolerant) {
  const auto& cache = testing::RingRayCache(640, 480);
  const Rig& rig = cache.rig();
  std::vector<cv::Mat> masks = cache.Render(testing::StickFigure());
  // One bad silhouette (a rectangle erased) and one unknown camera make the votes interesting.
  cv::rectangle(masks[5], cv::Rect(200, 100, 120, 150), cv::Scalar(0), cv::FILLED);
  masks[9] = cv::Mat();
  const auto views = Views(rig, masks);
  const VoxelGrid grid = VoxelGrid::Over(rig.capture_volume, 0.015);
  for (int k : {0, 1, 2}) {
    const CarveRule rule{k, k + 2};
    SCOPED_TRACE("max_rejections " + std::to_string(k));
    const CarveVotes dense = CarveDense(grid, views, rule);
    for (int top : k == 0 ? std::vector<int>{4, 16, 64} : std::vector<int>{16}) {
      SCOPED_TRACE("top cell " + std::to_string(top));
      ExpectSame(CarveOctree(grid, views, rule, top), dense);
    }
  }
}

TEST(CarverAgreement, ShapesAtOtherVoxelSizesAndPartialViews) {
  const auto& cache = testing::RingRayCache(640, 480);
  Rig rig = cache.rig();
  Shape scene;
  scene.parts.push_back(Primitive::Sphere({0.3, -0.2, 1.2}, 0.25));
  scene.parts.push_back(Primitive::Box({-0.4, 0.3, 0.5}, {0.2, 0.15, 0.3}));
  scene.parts.push_back(Primitive::Capsule({-0.5, -0.5, 1.8}, {0.2, -0.6, 1.9}, 0.08));
  const std::vector<cv::Mat> masks = cache.Render(scene);
  // Zoom two cameras in after rendering: they now see only part of the volume (and their masks no
  // longer match the scene, which does not matter for agreement).
  rig.cameras[0].K(0, 0) *= 2.0;
  rig.cameras[0].K(1, 1) *= 2.0;
  rig.cameras[11].K(0, 0) *= 3.0;
  rig.cameras[11].K(1, 1) *= 3.0;
  const auto views = Views(rig, masks, 0.5f);
  for (double voxel : {0.023, 0.019}) {
    const VoxelGrid grid = VoxelGrid::Over(rig.capture_volume, voxel);
    for (int k : {0, 1}) {
      const CarveRule rule{k, 2};
      SCOPED_TRACE("voxel " + std::to_string(voxel) + " k " + std::to_string(k));
      ExpectSame(CarveOctree(grid, views, rule, 32), CarveDense(grid, views, rule));
    }
  }
}

}  // namespace
}  // namespace hullcap
