#include "rigs/camera.h"
#include "rigs/ring_rig.h"

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>

#include <random>

namespace hullcap {
namespace {

Camera TestCamera() {
  RingRigOptions o;
  o.k1 = -0.2;
  o.k2 = 0.1;
  o.p1 = 0.002;
  o.p2 = -0.001;
  o.k3 = 0.01;
  return MakeRingRig(o).cameras[3];
}

TEST(Camera, ProjectionAgreesWithOpenCV) {
  const Camera cam = TestCamera();
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<cv::Point3d> pts;
  for (int i = 0; i < 500; ++i) pts.emplace_back(u(rng), u(rng), 1.1 + u(rng));
  cv::Mat R(3, 3, CV_64F), t(3, 1, CV_64F), K(3, 3, CV_64F), d(1, 5, CV_64F);
  for (int r = 0; r < 3; ++r) {
    t.at<double>(r) = cam.cam_from_world_t[r];
    for (int c = 0; c < 3; ++c) {
      R.at<double>(r, c) = cam.cam_from_world_R(r, c);
      K.at<double>(r, c) = cam.K(r, c);
    }
  }
  for (int k = 0; k < 5; ++k) d.at<double>(k) = cam.dist[k];
  cv::Mat rvec;
  cv::Rodrigues(R, rvec);
  std::vector<cv::Point2d> ref;
  cv::projectPoints(pts, rvec, t, K, d, ref);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    Eigen::Vector2d uv;
    ASSERT_TRUE(cam.Project({pts[i].x, pts[i].y, pts[i].z}, &uv));
    EXPECT_NEAR(uv.x(), ref[i].x, 1e-6);
    EXPECT_NEAR(uv.y(), ref[i].y, 1e-6);
  }
}

TEST(Camera, UnprojectionRoundTripWithDistortion) {
  const Camera cam = TestCamera();
  double worst = 0;
  for (int v = 0; v < cam.height; v += 37)
    for (int u = 0; u < cam.width; u += 41) {
      const Eigen::Vector2d px(u, v);
      const Eigen::Vector3d ray = cam.PixelRay(px);
      const Eigen::Vector3d X = cam.Centre() + 3.0 * ray;
      Eigen::Vector2d back;
      ASSERT_TRUE(cam.Project(X, &back));
      worst = std::max(worst, (back - px).norm());
    }
  EXPECT_LT(worst, 1e-8);
}

TEST(Camera, RayPassesThroughProjectedPoint) {
  const Camera cam = TestCamera();
  const Eigen::Vector3d X(0.3, -0.2, 1.4);
  Eigen::Vector2d uv;
  ASSERT_TRUE(cam.Project(X, &uv));
  const Eigen::Vector3d ray = cam.PixelRay(uv);
  const Eigen::Vector3d to_x = (X - cam.Centre()).normalized();
  EXPECT_LT((ray - to_x).norm(), 1e-9);
}

TEST(Camera, BatchAgreesWithSingle) {
  const Camera cam = TestCamera();
  std::mt19937 rng(2);
  std::uniform_real_distribution<float> u(-1.5f, 1.5f);
  const std::size_t n = 100000;  // large enough to take the parallel path
  std::vector<float> xyz(3 * n), uv(2 * n);
  std::vector<std::uint8_t> front(n);
  for (std::size_t i = 0; i < n; ++i) {
    xyz[3 * i] = u(rng);
    xyz[3 * i + 1] = u(rng);
    xyz[3 * i + 2] = 1.1f + u(rng);
  }
  // One point behind the camera.
  const Eigen::Vector3d behind = cam.Centre() - 2.0 * cam.cam_from_world_R.row(2).transpose();
  for (int k = 0; k < 3; ++k) xyz[k] = float(behind[k]);
  cam.ProjectBatch(xyz.data(), n, uv.data(), front.data());
  EXPECT_EQ(front[0], 0);
  double worst = 0;
  for (std::size_t i = 1; i < n; ++i) {
    Eigen::Vector2d ref;
    const bool ok = cam.Project({xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]}, &ref);
    ASSERT_EQ(ok, front[i] == 1) << i;
    if (!ok) continue;
    worst = std::max(worst, std::abs(ref.x() - uv[2 * i]) + std::abs(ref.y() - uv[2 * i + 1]));
  }
  EXPECT_LT(worst, 2e-2);  // float precision on ~1000 px coordinates
}

TEST(Camera, CentreIsAtZeroDepth) {
  const Camera cam = TestCamera();
  EXPECT_LT(cam.ToCamera(cam.Centre()).norm(), 1e-12);
}

}  // namespace
}  // namespace hullcap
