// The board renderer against the camera model, and the detector against both: corners found in
// rendered images must sit where the camera projects the board's true corners (the renderer traces
// rays through the inverse distortion, the projection applies the forward distortion: two independent
// paths), with no systematic offset.
#include "rigs/calibration/board_detection.h"
#include "rigs/ring_rig.h"
#include "sim/boards/board_placements.h"
#include "sim/boards/board_renderer.h"
#include "tests/calibration/simulated_views.h"

#include <gtest/gtest.h>
#include <opencv2/aruco/charuco.hpp>

#include <algorithm>
#include <cmath>

namespace hullcap {
namespace {

TEST(BoardRender, CornerLayoutMatchesOpenCv) {
  sim::CharucoBoardSpec spec;
  auto board = cv::aruco::CharucoBoard::create(spec.squares_x, spec.squares_y, float(spec.square_length),
                                               float(spec.marker_length),
                                               cv::aruco::getPredefinedDictionary(cv::aruco::DICT_4X4_50));
  const CalibrationBoard cb = testing::ToCalibrationBoard(spec);
  ASSERT_EQ(int(board->chessboardCorners.size()), spec.CornerCount());
  for (int id = 0; id < spec.CornerCount(); ++id) {
    const cv::Point3f p = board->chessboardCorners[id];
    EXPECT_NEAR((spec.CornerPosition(id) - Eigen::Vector3d(p.x, p.y, p.z)).norm(), 0.0, 1e-6);
    EXPECT_NEAR((cb.CornerPosition(id) - Eigen::Vector3d(p.x, p.y, p.z)).norm(), 0.0, 1e-6);
  }
}

TEST(BoardRender, FrontoParallelCornerLandsOnItsPixel) {
  // No distortion, board 2.5 m in front: a 0.25 m square is 40 px and corner 0 sits exactly on pixel
  // centre (340, 240); without noise the detector must return it to a small fraction of a pixel.
  sim::CharucoBoardSpec spec;
  Camera cam;
  cam.name = "c";
  cam.width = 640;
  cam.height = 480;
  cam.K << 400, 0, 300, 0, 400, 200, 0, 0, 1;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(0, 0, 2.5);
  sim::BoardRenderOptions ro;
  ro.noise_sigma = 0;
  ro.shading = 0;
  const cv::Mat img = sim::BoardRenderer(spec, ro).Render(cam, T, cv::Mat(), 1);
  // The pixel on the corner is half paper, half ink on each axis: grey.
  const int grey = img.at<cv::Vec3b>(240, 340)[0];
  EXPECT_NEAR(grey, 0.5 * (ro.paper_level + ro.ink_level), 2.0);
  const BoardDetection d = BoardDetector(testing::ToCalibrationBoard(spec)).Detect(img);
  ASSERT_GT(d.size(), 0);
  ASSERT_EQ(d.ids[0], 0);
  EXPECT_NEAR(d.corners[0].x(), 340.0, 0.02);
  EXPECT_NEAR(d.corners[0].y(), 240.0, 0.02);
}

TEST(BoardRender, DetectedCornersMatchProjectedTruth) {
  RingRigOptions ro;
  ro.width = 640;
  ro.height = 480;
  const Rig rig = MakeRingRig(ro);
  sim::CharucoBoardSpec spec;
  sim::BoardPlacementOptions po;
  po.held_count = 10;
  po.seed = 7;
  const auto placements = sim::MakeBoardPlacements(rig, spec, po);
  const BoardObservations obs = testing::RenderAndDetect(rig, spec, placements, {}, 1);
  std::vector<double> errors;
  Eigen::Vector2d mean_signed = Eigen::Vector2d::Zero();
  for (int c = 0; c < rig.CameraCount(); ++c) {
    for (std::size_t f = 0; f < placements.size(); ++f) {
      const BoardDetection& d = obs.views[c][f];
      for (int i = 0; i < d.size(); ++i) {
        Eigen::Vector2d uv;
        ASSERT_TRUE(rig.cameras[c].Project(placements[f].world_from_board * spec.CornerPosition(d.ids[i]), &uv));
        errors.push_back((uv - d.corners[i]).norm());
        mean_signed += d.corners[i] - uv;
      }
    }
  }
  ASSERT_GT(errors.size(), 300u);
  mean_signed /= double(errors.size());
  std::sort(errors.begin(), errors.end());
  const double median = errors[errors.size() / 2];
  const double p95 = errors[errors.size() * 95 / 100];
  std::printf("%zu corners: median error %.3f px, 95%% %.3f px, max %.3f px, mean offset (%.3f, %.3f) px\n",
              errors.size(), median, p95, errors.back(), mean_signed.x(), mean_signed.y());
  EXPECT_LT(median, 0.1);
  EXPECT_LT(p95, 0.4);
  EXPECT_LT(mean_signed.norm(), 0.05);  // no systematic offset (OpenCV's own interpolation has ~0.7 px)
}

}  // namespace
}  // namespace hullcap
