#include "common/input_error.h"
#include "sim/motion.h"
#include "sim/studio_renderer.h"
#include "sim_test_support.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>
#include <tbb/global_control.h>

#include <algorithm>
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

// Hard shadows: the floor's brightness against the same view without any shadow, on floor pixels
// more than 2 pixels from the body (out of reach of the lens blur); elsewhere -1.
cv::Mat FloorRatio(const RenderedView& shadowed, const RenderedView& unshadowed) {
  cv::Mat near_body;
  cv::dilate(shadowed.true_mask, near_body, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(5, 5)));
  cv::Mat ratio(shadowed.image.size(), CV_32FC1, cv::Scalar(-1.0f));
  for (int y = 0; y < ratio.rows; ++y)
    for (int x = 0; x < ratio.cols; ++x) {
      if (near_body.at<std::uint8_t>(y, x)) continue;
      const cv::Vec3b a = shadowed.image.at<cv::Vec3b>(y, x), b = unshadowed.image.at<cv::Vec3b>(y, x);
      if (b[0] > 60) ratio.at<float>(y, x) = float(a[0] + a[1] + a[2]) / float(b[0] + b[1] + b[2]);
    }
  return ratio;
}

// Largest change of the ratio between two neighbouring floor pixels (per pixel).
double SteepestStep(const cv::Mat& ratio) {
  double steepest = 0;
  for (int y = 0; y + 1 < ratio.rows; ++y)
    for (int x = 0; x + 1 < ratio.cols; ++x) {
      const float r = ratio.at<float>(y, x), right = ratio.at<float>(y, x + 1), down = ratio.at<float>(y + 1, x);
      if (r < 0) continue;
      if (right >= 0) steepest = std::max(steepest, double(std::abs(r - right)));
      if (down >= 0) steepest = std::max(steepest, double(std::abs(r - down)));
    }
  return steepest;
}

TEST(StudioRenderer, ShadowStyleNamesRoundTrip) {
  for (ShadowStyle s : {ShadowStyle::kSoft, ShadowStyle::kHard}) EXPECT_EQ(ParseShadowStyle(ShadowStyleName(s)), s);
  EXPECT_THROW(ParseShadowStyle("spot"), InputError);
  StudioOptions o;
  o.light_gradient = 2.5;
  EXPECT_NE(o.Check().find("light_gradient"), std::string::npos);
}

TEST(StudioRenderer, HardShadowsAreDarkSharpAndLeaveTheTrueMaskAlone) {
  const Performer& p = AveragePerformer();
  const Rig rig = testing::SmallRing(640, 480);
  StudioOptions hard, soft, none;
  hard.noise_sigma = soft.noise_sigma = none.noise_sigma = 0;
  hard.shadows = ShadowStyle::kHard;
  none.contact_shadow = false;
  const StudioRenderer rh(rig, hard), rs(rig, soft), rn(rig, none);
  const SimPose pose = MotionPose(Motion::kScanPose, p, 0);
  const PoseTruth t = p.Truth(pose);
  // The chest's shadow from the key light (the light that shades the body), and the floor point
  // as far on the lit side.
  const Eigen::Vector3d key = Eigen::Vector3d(0.35, -0.55, 0.76).normalized();
  const Eigen::Vector3d chest = t.joint_position[int(SimSegment::kChest)];
  const Eigen::Vector3d shadow = chest - (chest.z() / key.z()) * key;
  const Eigen::Vector3d lit(2 * chest.x() - shadow.x(), 2 * chest.y() - shadow.y(), 0.0);
  // The left toe (its bone's end) on the floor, and the foot's direction along the floor.
  const Eigen::Vector3d ankle = t.joint_position[int(SimSegment::kLeftFoot)];
  const Eigen::Vector3d toe(t.segment_end[int(SimSegment::kLeftFoot)].x(), t.segment_end[int(SimSegment::kLeftFoot)].y(), 0);
  const Eigen::Vector3d foot_dir = Eigen::Vector3d(toe.x() - ankle.x(), toe.y() - ankle.y(), 0).normalized();
  int cast_seen = 0, toe_seen = 0;
  for (int c = 0; c < rig.CameraCount(); c += 3) {
    const RenderedView h = rh.Render(c, p, pose, 1), s = rs.Render(c, p, pose, 1), n = rn.Render(c, p, pose, 1);
    EXPECT_EQ(cv::norm(h.true_mask, n.true_mask, cv::NORM_INF), 0.0) << "camera " << c;
    EXPECT_EQ(cv::norm(s.true_mask, n.true_mask, cv::NORM_INF), 0.0) << "camera " << c;
    const cv::Mat hr = FloorRatio(h, n), sr = FloorRatio(s, n);
    double lo, hi;
    cv::minMaxLoc(hr, &lo, &hi, nullptr, nullptr, hr >= 0);
    EXPECT_GE(lo, 0.25 - 0.02) << "camera " << c << ": never more than 75 % darker";
    EXPECT_LE(lo, 0.45) << "camera " << c << ": some floor is at least 55 % darker";
    // Sharp: the hard edges fall by more than a quarter of the brightness from one pixel to the
    // next, twice as steep as the soft shadow's steepest.
    const double hard_step = SteepestStep(hr), soft_step = SteepestStep(sr);
    EXPECT_GT(hard_step, 0.25) << "camera " << c;
    EXPECT_GT(hard_step, 2 * soft_step) << "camera " << c;
    const auto at = [&](const Eigen::Vector3d& X, float* r) {
      Eigen::Vector2d uv;
      if (!rig.cameras[c].Project(X, &uv) || !rig.cameras[c].InImage(uv)) return false;
      *r = hr.at<float>(int(std::lround(uv.y())), int(std::lround(uv.x())));
      return *r >= 0;
    };
    float r = 0;
    if (at(shadow, &r)) {
      ++cast_seen;
      EXPECT_NEAR(r, 0.5, 0.05) << "camera " << c << ": the chest's shadow is 50 % darker";
      if (at(lit, &r)) {
        EXPECT_NEAR(r, 1.0, 0.03) << "camera " << c << ": the lit side is not darkened";
      }
    }
    // The contact shadow touches the shoe: 1 cm beyond the toe it is 60 % darker, 8 cm beyond lit.
    const auto floor_at = [&](double beyond, float* r) {
      const Eigen::Vector3d X = toe + beyond * foot_dir;
      Eigen::Vector2d uv;
      if (!rig.cameras[c].Project(X, &uv) || !rig.cameras[c].InImage(uv)) return false;
      const cv::Point q(int(std::lround(uv.x())), int(std::lround(uv.y())));
      const cv::Rect around = cv::Rect(q.x - 1, q.y - 1, 3, 3) & cv::Rect(0, 0, n.image.cols, n.image.rows);
      if (cv::countNonZero(h.true_mask(around)) > 0) return false;
      const cv::Vec3b a = h.image.at<cv::Vec3b>(q), b = n.image.at<cv::Vec3b>(q);
      *r = float(a[0] + a[1] + a[2]) / float(b[0] + b[1] + b[2]);
      return true;
    };
    if (floor_at(0.01, &r)) {
      ++toe_seen;
      EXPECT_NEAR(r, 0.4, 0.06) << "camera " << c << ": next to the shoe";
      if (floor_at(0.08, &r)) {
        EXPECT_GT(r, 0.9) << "camera " << c << ": 8 cm from the shoe";
      }
    }
  }
  EXPECT_GE(cast_seen, 2);
  EXPECT_GE(toe_seen, 2);
}

TEST(StudioRenderer, HardShadowsAreDeterministic) {
  const Performer& p = AveragePerformer();
  const Rig rig = testing::SmallRing(160, 120);
  StudioOptions o;
  o.shadows = ShadowStyle::kHard;
  const SimPose pose = MotionPose(Motion::kWalkInPlace, p, 33);
  const auto a = StudioRenderer(rig, o).RenderFrameset(p, pose, 7);
  std::vector<RenderedView> b;
  {
    tbb::global_control single(tbb::global_control::max_allowed_parallelism, 1);
    b = StudioRenderer(rig, o).RenderFrameset(p, pose, 7);
  }
  for (int c = 0; c < rig.CameraCount(); ++c) EXPECT_EQ(cv::norm(a[c].image, b[c].image, cv::NORM_INF), 0.0) << c;
}

TEST(StudioRenderer, LightGradientScalesTheUnevenLight) {
  const Rig rig = testing::SmallRing(320, 240);
  StudioOptions even, strong;
  even.noise_sigma = strong.noise_sigma = 0;
  strong.light_gradient = 2.0;
  for (int c : {0, 5, 11}) {
    cv::Mat a, b;
    cv::extractChannel(StudioRenderer(rig, even).RenderCleanPlate(c, 1), a, 0);
    cv::extractChannel(StudioRenderer(rig, strong).RenderCleanPlate(c, 1), b, 0);
    double alo, ahi, blo, bhi;
    cv::minMaxLoc(a, &alo, &ahi);
    cv::minMaxLoc(b, &blo, &bhi);
    EXPECT_GT(bhi - blo, 1.5 * (ahi - alo)) << "camera " << c;
    EXPECT_LT(bhi, 255) << "camera " << c << ": the blue is not clipped";
  }
}

}  // namespace
}  // namespace hullcap::sim
