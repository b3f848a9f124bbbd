// One corrupted silhouette: the strict hull loses the limb, the tolerant rule (max_rejections = 1)
// recovers it and names the camera. Flagged outcomes: empty hull, hull on the boundary, unknown
// cameras, too few silhouettes, bad input.
#include "carve/carve_frameset.h"
#include "carve/hull_accuracy.h"
#include "common/input_error.h"
#include "tests/carve/analytic_scene.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

namespace hullcap {
namespace {

using testing::Primitive;
using testing::Shape;

// Erases the pixels of one part of the shape from a camera's mask (a limb "keyed away").
void ErasePart(const testing::RayCache& cache, const Primitive& part, int camera, cv::Mat* mask) {
  Shape limb;
  limb.parts.push_back(part);
  const cv::Mat limb_mask = cache.Render(limb)[std::size_t(camera)];
  mask->setTo(0, limb_mask);
}

TEST(Robustness, OneBadSilhouetteIsSurvivedAndNamed) {
  const auto& cache = testing::RingRayCache(640, 480);
  const Rig& rig = cache.rig();
  const Shape figure = testing::StickFigure();
  std::vector<cv::Mat> masks = cache.Render(figure);
  const int bad = 6;
  ErasePart(cache, figure.parts[5], bad, &masks[bad]);  // the right arm
  const OccupancyGrid truth = testing::ShapeOccupancy(figure, VoxelGrid::Over(rig.capture_volume, 0.01));

  CarveOptions strict;
  strict.mesh = strict.surface = false;
  const CarveResult r0 = CarveFrameset(rig, masks, strict);
  const HullAccuracy a0 = CompareToTruth(r0.occupancy, truth);
  CarveOptions tolerant = strict;
  tolerant.max_rejections = 1;
  const CarveResult r1 = CarveFrameset(rig, masks, tolerant);
  const HullAccuracy a1 = CompareToTruth(r1.occupancy, truth);
  std::printf("strict: %s\ntolerant: %s\n", a0.Summary().c_str(), a1.Summary().c_str());
  for (const CameraAgreement& c : r1.cameras) std::printf("  %s %.4f", c.camera.c_str(), c.disagreement);
  std::printf("\n");
  EXPECT_LT(a0.contained_fraction, 0.98) << "the erased arm should be missing from the strict hull";
  EXPECT_GE(a1.contained_fraction, 0.995);
  ASSERT_EQ(r1.suspect_camera, bad);
  EXPECT_EQ(r1.cameras[bad].camera, "cam06");
  // The bad camera stands out from the others.
  double others = 0;
  for (int c = 0; c < rig.CameraCount(); ++c)
    if (c != bad) others = std::max(others, r1.cameras[c].disagreement);
  EXPECT_GT(r1.cameras[bad].disagreement, 3 * others);
  bool warned = false;
  for (const std::string& w : r1.warnings) warned |= w.find("cam06") != std::string::npos;
  EXPECT_TRUE(warned);
  // Without a bad camera nobody is suspect.
  const CarveResult clean = CarveFrameset(rig, cache.Render(figure), tolerant);
  EXPECT_EQ(clean.suspect_camera, -1);
}

TEST(Robustness, UnknownCameraCarvesNothing) {
  const auto& cache = testing::RingRayCache(640, 480);
  Shape s;
  s.parts.push_back(Primitive::Sphere({0, 0, 1.0}, 0.3));
  std::vector<cv::Mat> masks = cache.Render(s);
  CarveOptions opt;
  opt.mesh = opt.surface = false;
  const CarveResult all = CarveFrameset(cache.rig(), masks, opt);
  masks[3] = cv::Mat();
  const CarveResult fewer = CarveFrameset(cache.rig(), masks, opt);
  EXPECT_EQ(fewer.cameras_used, 15);
  EXPECT_FALSE(fewer.cameras[3].used);
  EXPECT_EQ(fewer.status, CarveStatus::kOk);
  ASSERT_FALSE(fewer.warnings.empty());
  EXPECT_NE(fewer.warnings[0].find("cam03"), std::string::npos);
  // Dropping a camera can only add voxels, never remove them.
  std::int64_t removed = 0;
  for (std::size_t i = 0; i < all.occupancy.occupied.size(); ++i) removed += all.occupancy.occupied[i] && !fewer.occupancy.occupied[i];
  EXPECT_EQ(removed, 0);
  EXPECT_GE(fewer.occupied_voxels, all.occupied_voxels);
}

TEST(Robustness, FlaggedOutcomes) {
  const auto& cache = testing::RingRayCache(640, 480);
  const Rig& rig = cache.rig();
  CarveOptions opt;
  std::vector<cv::Mat> empty;
  for (const Camera& c : rig.cameras) empty.emplace_back(c.height, c.width, CV_8UC1, cv::Scalar(0));
  const CarveResult e = CarveFrameset(rig, empty, opt);
  EXPECT_EQ(e.status, CarveStatus::kEmptyHull);
  EXPECT_FALSE(e.reason.empty());
  EXPECT_TRUE(e.mesh.empty());

  std::vector<cv::Mat> full;
  for (const Camera& c : rig.cameras) full.emplace_back(c.height, c.width, CV_8UC1, cv::Scalar(255));
  opt.mesh = false;
  const CarveResult f = CarveFrameset(rig, full, opt);
  EXPECT_EQ(f.status, CarveStatus::kTouchesBoundary);
  EXPECT_NE(f.reason.find("+z"), std::string::npos) << f.reason;
  EXPECT_EQ(f.touched_faces.size(), 5u);  // not the floor
  EXPECT_EQ(f.occupied_voxels, f.occupancy.grid.Count());

  // A shape standing on the floor is fine; one poking out of a side is flagged with that side.
  Shape s;
  s.parts.push_back(Primitive::Box({0.0, 0.0, 0.5}, {0.2, 0.2, 0.5}));
  EXPECT_EQ(CarveFrameset(rig, cache.Render(s), opt).status, CarveStatus::kOk);
  s.parts.push_back(Primitive::Capsule({0.0, 0.0, 0.8}, {1.3, 0.0, 0.8}, 0.05));
  const CarveResult side = CarveFrameset(rig, cache.Render(s), opt);
  EXPECT_EQ(side.status, CarveStatus::kTouchesBoundary);
  EXPECT_EQ(side.touched_faces, std::vector<std::string>{"+x"});

  std::vector<cv::Mat> none(rig.cameras.size());
  none[0] = full[0];
  const CarveResult n = CarveFrameset(rig, none, opt);
  EXPECT_EQ(n.status, CarveStatus::kTooFewSilhouettes);
  EXPECT_NE(n.reason.find("1 of 16"), std::string::npos) << n.reason;
}

TEST(Robustness, BadInputNamesTheField) {
  const auto& cache = testing::RingRayCache(640, 480);
  const Rig& rig = cache.rig();
  CarveOptions opt;
  opt.min_views = 1;
  opt.max_rejections = 1;
  EXPECT_NE(opt.Check().find("min_views"), std::string::npos);
  opt = {};
  opt.top_cell_voxels = 12;
  EXPECT_NE(opt.Check().find("top_cell_voxels"), std::string::npos);
  opt = {};
  opt.voxel_size = 0;
  EXPECT_THROW(CarveFrameset(rig, std::vector<cv::Mat>(16), opt), InputError);
  EXPECT_THROW(CarveFrameset(rig, std::vector<cv::Mat>(3), CarveOptions{}), InputError);
  std::vector<cv::Mat> masks(16);
  masks[7] = cv::Mat(10, 10, CV_8UC1, cv::Scalar(0));
  try {
    CarveFrameset(rig, masks, CarveOptions{});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cam07"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace hullcap
