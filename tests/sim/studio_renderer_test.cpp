#include "sim/motion.h"
#include "sim/studio_renderer.h"
#include "sim_test_support.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>
#include <tbb/global_control.h>

#include <random>

namespace hullcap::sim {
namespace {

using testing::AveragePerformer;

// Pixels where the true mask disagrees with an exact ray cast through the pixel centre; every
// disagreement must touch the outline (a 1-pixel neighbour of the other value).
struct Agreement {
  int sampled = 0, disagree = 0, away_from_outline = 0;
};
Agreement CompareWithRays(const Camera& cam, const cv::Mat& mask, const TriangleMesh& mesh, int stride, int seed) {
  Agreement a;
  const testing::RayCaster caster(mesh);
  cv::Mat nonzero;
  cv::findNonZero(mask, nonzero);
  const cv::Rect box = nonzero.empty() ? cv::Rect(0, 0, cam.width, cam.height) : cv::boundingRect(nonzero);
  const cv::Rect area = (box + cv::Size(8, 8) - cv::Point(4, 4)) & cv::Rect(0, 0, cam.width, cam.height);
  std::mt19937 rng(seed);
  for (int v = area.y; v < area.y + area.height; ++v)
    for (int u = area.x + int(rng() % stride); u < area.x + area.width; u += stride) {
      const Eigen::Vector3d dir = cam.PixelRay(Eigen::Vector2d(u, v));
      const bool hit = caster.Hits(cam.Centre(), dir);
      const bool drawn = mask.at<std::uint8_t>(v, u) == 255;
      ++a.sampled;
      if (hit == drawn) continue;
      ++a.disagree;
      bool outline = false;
      for (int dv = -1; dv <= 1; ++dv)
        for (int du = -1; du <= 1; ++du) {
          const int uu = u + du, vv = v + dv;
          if (uu >= 0 && vv >= 0 && uu < cam.width && vv < cam.height && (mask.at<std::uint8_t>(vv, uu) == 255) != drawn)
            outline = true;
        }
      a.away_from_outline += !outline;
    }
  return a;
}

TEST(StudioRenderer, TrueMaskAgreesWithRayCasting) {
  const Performer& p = AveragePerformer();
  Rig rig = testing::SmallRing(160, 120);
  // One camera with strong distortion and skew-free but off-centre principal point.
  rig.cameras[3].dist = {-0.25, 0.08, 0.002, -0.001, 0.0};
  rig.cameras[3].K(0, 2) += 6;
  const StudioRenderer r(rig, StudioOptions{});
  for (Motion m : {Motion::kGestures, Motion::kSquatLift}) {
    const SimPose pose = MotionPose(m, p, 70);
    const TriangleMesh mesh = p.PosedMesh(pose);
    for (int c : {0, 3, 9}) {
      const RenderedView view = r.Render(c, p, pose, 1);
      const Agreement a = CompareWithRays(rig.cameras[c], view.true_mask, mesh, 1, c);
      EXPECT_GT(a.sampled, 800);
      EXPECT_EQ(a.away_from_outline, 0) << MotionName(m) << " camera " << c;
      EXPECT_LE(a.disagree, 2) << MotionName(m) << " camera " << c << " of " << a.sampled;
    }
  }
}

TEST(StudioRenderer, ProjectedJointsLieInsideTheTrueSilhouette) {
  const Performer& p = AveragePerformer();
  const Rig rig = testing::SmallRing(320, 240);
  StudioOptions so;
  so.noise_sigma = 0;
  const StudioRenderer r(rig, so);
  std::vector<Motion> motions = AllPerformanceMotions();
  motions.push_back(Motion::kScanPose);
  for (Motion m : motions) {
    const SimPose pose = MotionPose(m, p, DefaultFrameCount(m) / 2);
    const PoseTruth t = p.Truth(pose);
    const std::vector<RenderedView> views = r.RenderFrameset(p, pose, 3);
    for (int c = 0; c < rig.CameraCount(); ++c)
      for (int s = 0; s < kSimSegmentCount; ++s) {
        Eigen::Vector2d uv;
        ASSERT_TRUE(rig.cameras[c].Project(t.joint_position[s], &uv));
        ASSERT_TRUE(rig.cameras[c].InImage(uv));
        EXPECT_EQ(views[c].true_mask.at<std::uint8_t>(int(std::lround(uv.y())), int(std::lround(uv.x()))), 255)
            << MotionName(m) << " camera " << c << " joint " << SegmentName(SimSegment(s));
      }
  }
}

TEST(StudioRenderer, DeterministicNoiseWithTheRightSpread) {
  const Performer& p = AveragePerformer();
  const Rig rig = testing::SmallRing(160, 120);
  StudioOptions clean;
  clean.noise_sigma = 0;
  const StudioRenderer noisy(rig, StudioOptions{}), quiet(rig, clean);
  const SimPose pose = MotionPose(Motion::kWalkInPlace, p, 20);
  const auto a = noisy.RenderFrameset(p, pose, 42), b = noisy.RenderFrameset(p, pose, 42);
  const RenderedView single = noisy.Render(5, p, pose, 42);
  const auto c = noisy.RenderFrameset(p, pose, 43);
  for (int i = 0; i < rig.CameraCount(); ++i) {
    EXPECT_EQ(cv::norm(a[i].image, b[i].image, cv::NORM_INF), 0.0);
    EXPECT_EQ(cv::norm(a[i].true_mask, c[i].true_mask, cv::NORM_INF), 0.0);
    EXPECT_GT(cv::norm(a[i].image, c[i].image, cv::NORM_L1), 0.0);
  }
  EXPECT_EQ(cv::norm(single.image, a[5].image, cv::NORM_INF), 0.0);  // one camera = same pixels
  // Clean plates: fresh noise per seed, spread near the requested sigma (about 2 levels).
  const cv::Mat p0 = noisy.RenderCleanPlate(2, 1), p1 = noisy.RenderCleanPlate(2, 2), flat = quiet.RenderCleanPlate(2, 1);
  cv::Mat d0, d1;
  cv::subtract(p0, flat, d0, cv::noArray(), CV_32F);
  cv::subtract(p1, flat, d1, cv::noArray(), CV_32F);
  cv::Scalar mean, sd;
  cv::meanStdDev(d0.reshape(1), mean, sd);
  EXPECT_NEAR(sd[0], 2.0, 0.6);
  EXPECT_NEAR(mean[0], 0.0, 0.3);
  EXPECT_GT(cv::norm(d0, d1, cv::NORM_L1), 0.0);
}

TEST(StudioRenderer, SameImagesOnOneThreadAsOnMany) {
  const Rig rig = testing::SmallRing(160, 120);
  PerformerOptions po;
  po.mesh_cell = 0.012;
  const SimPose pose = MotionPose(Motion::kTurn, testing::AveragePerformer(), 70);
  std::vector<RenderedView> many, one;
  TriangleMesh mesh_many, mesh_one;
  {
    const Performer p(po);
    mesh_many = p.PosedMesh(pose);
    many = StudioRenderer(rig, StudioOptions{}).RenderFrameset(p, pose, 5);
  }
  {
    tbb::global_control single(tbb::global_control::max_allowed_parallelism, 1);
    const Performer p(po);
    mesh_one = p.PosedMesh(pose);
    one = StudioRenderer(rig, StudioOptions{}).RenderFrameset(p, pose, 5);
  }
  ASSERT_EQ(mesh_many.vertices.size(), mesh_one.vertices.size());
  for (std::size_t v = 0; v < mesh_one.vertices.size(); ++v) ASSERT_EQ(mesh_many.vertices[v], mesh_one.vertices[v]);
  for (int c = 0; c < rig.CameraCount(); ++c) {
    EXPECT_EQ(cv::norm(many[c].image, one[c].image, cv::NORM_INF), 0.0) << "camera " << c;
    EXPECT_EQ(cv::norm(many[c].true_mask, one[c].true_mask, cv::NORM_INF), 0.0) << "camera " << c;
  }
}

TEST(StudioRenderer, StudioIsBlueAndThePerformerIsNot) {
  const Performer& p = AveragePerformer();
  const Rig rig = testing::SmallRing(320, 240);
  const StudioRenderer r(rig, StudioOptions{});
  const SimPose pose = MotionPose(Motion::kScanPose, p, 0);
  for (int c : {0, 8, 13}) {
    const RenderedView v = r.Render(c, p, pose, 9);
    const cv::Mat plate = r.RenderCleanPlate(c, 9);
    int blue_bg = 0, bg = 0, blue_body = 0, body = 0;
    for (int y = 0; y < v.image.rows; ++y)
      for (int x = 0; x < v.image.cols; ++x) {
        const cv::Vec3b q = plate.at<cv::Vec3b>(y, x);
        ++bg;
        blue_bg += q[0] > q[1] + 40 && q[0] > 1.8 * q[1] && q[0] > 2 * q[2];
        if (v.true_mask.at<std::uint8_t>(y, x)) {
          const cv::Vec3b b = v.image.at<cv::Vec3b>(y, x);
          ++body;
          blue_body += b[0] > b[1] + 60 && b[0] > b[2] + 60;
        }
      }
    EXPECT_GT(blue_bg, 0.99 * bg) << "camera " << c;
    EXPECT_GT(body, 500) << "camera " << c;
    EXPECT_LT(blue_body, 0.02 * body) << "camera " << c;
    // Uneven lighting: the plate is not flat.
    double lo, hi;
    cv::Mat blue;
    cv::extractChannel(plate, blue, 0);
    cv::minMaxLoc(blue, &lo, &hi);
    EXPECT_GT(hi - lo, 25) << "camera " << c;
  }
}

TEST(StudioRenderer, MotionBlurAveragesPosesAndKeepsTheMiddleMask) {
  const Performer& p = AveragePerformer();
  const Rig rig = testing::SmallRing(160, 120);
  StudioOptions so;
  so.noise_sigma = 0;
  const StudioRenderer r(rig, so);
  std::vector<SimPose> poses;
  for (int i = 0; i < 3; ++i) poses.push_back(MotionPoseAt(Motion::kWalkInPlace, p, 1.0 + (i - 1) * 0.05));
  const RenderedView blurred = r.RenderShutter(4, p, poses, 1);
  const RenderedView sharp = r.Render(4, p, poses[1], 1);
  EXPECT_EQ(cv::norm(blurred.true_mask, sharp.true_mask, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(blurred.image, sharp.image, cv::NORM_L1), 1000.0);
}

TEST(StudioRenderer, ContactShadowDarkensTheFloorUnderTheFeet) {
  const Performer& p = AveragePerformer();
  const Rig rig = testing::SmallRing(320, 240);
  StudioOptions with, without;
  with.noise_sigma = without.noise_sigma = 0;
  without.contact_shadow = false;
  const SimPose pose = MotionPose(Motion::kScanPose, p, 0);
  const PoseTruth t = p.Truth(pose);
  const RenderedView a = StudioRenderer(rig, with).Render(1, p, pose, 1);
  const RenderedView b = StudioRenderer(rig, without).Render(1, p, pose, 1);
  // A floor point just in front of the left foot.
  const Eigen::Vector3d floor(t.segment_end[int(SimSegment::kLeftFoot)].x(), t.segment_end[int(SimSegment::kLeftFoot)].y() - 0.03, 0);
  Eigen::Vector2d uv;
  ASSERT_TRUE(rig.cameras[1].Project(floor, &uv));
  const cv::Point px(int(std::lround(uv.x())), int(std::lround(uv.y())));
  ASSERT_EQ(a.true_mask.at<std::uint8_t>(px), 0);
  EXPECT_LT(a.image.at<cv::Vec3b>(px)[0] + 10, b.image.at<cv::Vec3b>(px)[0]);
}

}  // namespace
}  // namespace hullcap::sim
