// The scan checks and the frontal silhouette features on a voxel stick figure made of capsules
// (independent of the simulator): a good A-pose, and each bad scan the builder must name.
#include "common/input_error.h"
#include "skeleton/scan/scan_body.h"
#include "skeleton/scan/scan_view.h"
#include "skeleton/scan/silhouette_features.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <cstdlib>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace hullcap {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

struct Capsule {
  Eigen::Vector3d a, b;
  double r;
};

double CapsuleDistance(const Eigen::Vector3d& p, const Capsule& c) {
  const Eigen::Vector3d ab = c.b - c.a;
  const double t = std::clamp((p - c.a).dot(ab) / std::max(1e-12, ab.squaredNorm()), 0.0, 1.0);
  return (p - (c.a + t * ab)).norm() - c.r;
}

struct FigureOptions {
  double arm_deg = 40;   // arms from the torso
  double leg_deg = 7;    // legs from vertical
  double turn_deg = 0;   // about world Z; 0 = facing -Y
  Eigen::Vector3d shift = Eigen::Vector3d::Zero();
};

// A 1.74 m figure facing -Y (its left is +X), feet pointing forward.
std::vector<Capsule> Figure(const FigureOptions& o) {
  std::vector<Capsule> c;
  const double ca = std::cos(o.arm_deg * kDeg), sa = std::sin(o.arm_deg * kDeg);
  const double cl = std::cos(o.leg_deg * kDeg), sl = std::sin(o.leg_deg * kDeg);
  c.push_back({{0, 0, 0.95}, {0, 0, 1.40}, 0.14});   // torso
  c.push_back({{0, 0, 1.42}, {0, 0, 1.55}, 0.05});   // neck
  c.push_back({{0, 0, 1.64}, {0, 0, 1.64}, 0.10});   // head
  for (int side = -1; side <= 1; side += 2) {
    const Eigen::Vector3d sh(side * 0.17, 0, 1.42), hip(side * 0.085, 0, 0.93);
    c.push_back({sh, sh + 0.75 * Eigen::Vector3d(side * sa, 0, -ca), 0.045});
    const Eigen::Vector3d ankle = hip + 0.86 * Eigen::Vector3d(side * sl, 0, -cl);
    c.push_back({hip, ankle, 0.06});
    c.push_back({Eigen::Vector3d(ankle.x(), 0.03, 0.04), Eigen::Vector3d(ankle.x(), -0.17, 0.035), 0.035});
  }
  const Eigen::AngleAxisd turn(o.turn_deg * kDeg, Eigen::Vector3d::UnitZ());
  for (Capsule& k : c) k.a = turn * k.a + o.shift, k.b = turn * k.b + o.shift;
  return c;
}

OccupancyGrid Rasterise(const std::vector<Capsule>& caps, double voxel = 0.01) {
  OccupancyGrid g;
  g.grid = VoxelGrid::Over(CaptureVolume{}, voxel);
  g.occupied.assign(std::size_t(g.grid.Count()), 0);
  for (int k = 0; k < g.grid.dims.z(); ++k)
    for (int j = 0; j < g.grid.dims.y(); ++j)
      for (int i = 0; i < g.grid.dims.x(); ++i) {
        const Eigen::Vector3d p = g.grid.Centre(i, j, k);
        for (const Capsule& c : caps)
          if (CapsuleDistance(p, c) <= 0) {
            g.occupied[std::size_t(g.grid.Index(i, j, k))] = 1;
            break;
          }
      }
  return g;
}

struct Analysed {
  ScanBody body;
  SilhouetteFeatures features;
  FrontalView view;
};

Analysed Analyse(const OccupancyGrid& hull) {
  Analysed a;
  a.body = ExtractScanBody(hull);
  if (a.body.status != ScanStatus::kOk) return a;
  const CanonicalVolume vol = ResampleCanonical(a.body.body, a.body);
  a.view = RenderFrontal(vol);
  SilhouetteFeatureOptions fo;
  fo.pixel = hull.grid.voxel_size;
  a.features = FindSilhouetteFeatures(a.view.mask, fo);
  if (std::getenv("SCAN_TEST_DUMP")) cv::imwrite(std::getenv("SCAN_TEST_DUMP"), a.view.mask);
  return a;
}

TEST(ScanFeatures, GoodScanPoseFindsFeaturesWhereTheFigureHasThem) {
  const Analysed a = Analyse(Rasterise(Figure({})));
  ASSERT_EQ(a.body.status, ScanStatus::kOk) << a.body.reason;
  EXPECT_LT(std::acos(a.body.forward.dot(Eigen::Vector3d(0, -1, 0))) / kDeg, 3.0);
  EXPECT_GT(a.body.feet_offset, 0.02);  // the feet point forward
  EXPECT_NEAR(a.body.height, 1.74, 0.015);
  ASSERT_TRUE(a.features.ok()) << a.features.reason;
  const SilhouetteFeatures& f = a.features;
  const FrontalView& v = a.view;
  auto world_l = [&](double u) { return v.L(u); };
  // Head top above the head centre, at 1.74 m.
  EXPECT_NEAR(v.Z(f.head_top.y()), 1.74, 0.015);
  // The crotch: where the torso's bottom sphere meets the legs, between 0.80 and 0.90 m.
  EXPECT_GT(v.Z(f.crotch.y()), 0.78);
  EXPECT_LT(v.Z(f.crotch.y()), 0.92);
  EXPECT_NEAR(world_l(f.crotch.x()), 0.0, 0.015);
  for (int side = 0; side < 2; ++side) {
    const double sigma = side == 0 ? 1.0 : -1.0;  // the performer's left is +l
    // Hand tip: the end of the arm capsule plus its radius along the arm.
    const double reach = 0.75 + 0.045;
    const Eigen::Vector2d tip(0.17 + reach * std::sin(40 * kDeg), 1.42 - reach * std::cos(40 * kDeg));
    EXPECT_NEAR(sigma * world_l(f.hand_tip[side].x()), tip.x(), 0.02) << side;
    EXPECT_NEAR(v.Z(f.hand_tip[side].y()), tip.y(), 0.02) << side;
    // Armpit: below the shoulder, at the torso's side.
    EXPECT_NEAR(sigma * world_l(f.armpit[side].x()), 0.15, 0.03) << side;
    EXPECT_GT(v.Z(f.armpit[side].y()), 1.25) << side;
    EXPECT_LT(v.Z(f.armpit[side].y()), 1.42) << side;
    EXPECT_FALSE(f.arm_rows[side].empty());
    EXPECT_FALSE(f.leg_rows[side].empty());
  }
  // Neck: the narrowest row between head and shoulders is the 10 cm neck.
  EXPECT_NEAR((f.neck[0].x() - f.neck[1].x()) * v.pixel, 0.10, 0.02);
  EXPECT_GT(v.Z(f.neck_row), 1.40);
  EXPECT_LT(v.Z(f.neck_row), 1.56);
  // The outline's deepest defects include the crotch.
  EXPECT_FALSE(f.defects.empty());
}

TEST(ScanFeatures, TurnedSlightlyIsStillAScanAndTheFacingFollows) {
  FigureOptions o;
  o.turn_deg = 15;
  const Analysed a = Analyse(Rasterise(Figure(o)));
  ASSERT_EQ(a.body.status, ScanStatus::kOk) << a.body.reason;
  const Eigen::Vector3d expected = Eigen::AngleAxisd(15 * kDeg, Eigen::Vector3d::UnitZ()) * Eigen::Vector3d(0, -1, 0);
  EXPECT_LT(std::acos(std::min(1.0, a.body.forward.dot(expected))) / kDeg, 3.0);
  EXPECT_NEAR(a.body.facing_error_deg, 15, 3);
  EXPECT_TRUE(a.features.ok()) << a.features.reason;
}

TEST(ScanFeatures, EmptyHullIsNamed) {
  OccupancyGrid g;
  g.grid = VoxelGrid::Over(CaptureVolume{}, 0.02);
  g.occupied.assign(std::size_t(g.grid.Count()), 0);
  const ScanBody b = ExtractScanBody(g);
  EXPECT_EQ(b.status, ScanStatus::kEmptyHull);
  EXPECT_NE(b.reason.find("empty"), std::string::npos) << b.reason;
}

TEST(ScanFeatures, TwoPeopleAreNamed) {
  std::vector<Capsule> caps = Figure({});
  caps.push_back({{0.7, 0.7, 0.1}, {0.7, 0.7, 1.6}, 0.15});  // someone standing behind to the side
  const ScanBody b = ExtractScanBody(Rasterise(caps));
  EXPECT_EQ(b.status, ScanStatus::kTwoPeople) << b.reason;
  EXPECT_NE(b.reason.find("two people"), std::string::npos) << b.reason;
  EXPECT_GE(b.component_voxels.size(), 2u);
}

TEST(ScanFeatures, SmallDebrisIsDroppedWithAWarning) {
  std::vector<Capsule> caps = Figure({});
  caps.push_back({{0.8, 0.8, 0.3}, {0.8, 0.8, 0.3}, 0.03});
  const ScanBody b = ExtractScanBody(Rasterise(caps));
  EXPECT_EQ(b.status, ScanStatus::kOk) << b.reason;
  ASSERT_FALSE(b.warnings.empty());
  EXPECT_NE(b.warnings[0].find("dropped"), std::string::npos);
  EXPECT_LT(b.body.OccupiedCount(), b.body_voxels + 1);
}

TEST(ScanFeatures, HullCutAtTheVolumeEdgeIsNamed) {
  FigureOptions o;
  o.shift = Eigen::Vector3d(0.36, 0, 0);  // the left hand leaves the volume through +x
  const ScanBody b = ExtractScanBody(Rasterise(Figure(o)));
  EXPECT_EQ(b.status, ScanStatus::kTouchesBoundary) << b.reason;
  EXPECT_NE(b.reason.find("+x"), std::string::npos) << b.reason;
}

TEST(ScanFeatures, PerformerFacingSidewaysOrBackwardsIsNamed) {
  for (double turn : {90.0, 180.0, -60.0}) {
    FigureOptions o;
    o.turn_deg = turn;
    const ScanBody b = ExtractScanBody(Rasterise(Figure(o)));
    EXPECT_EQ(b.status, ScanStatus::kNotFacing) << turn << ": " << b.reason;
    EXPECT_NE(b.reason.find("face"), std::string::npos) << b.reason;
    EXPECT_NEAR(b.facing_error_deg, std::abs(turn), 4) << turn;
  }
}

TEST(ScanFeatures, ArmsAgainstTheTorsoAreNamed) {
  FigureOptions o;
  o.arm_deg = 0;  // arms hanging at the torso's side, touching it
  const Analysed a = Analyse(Rasterise(Figure(o)));
  // Arms down leave little spread: either the frontal plane is not found or the arms are named.
  if (a.body.status == ScanStatus::kOk) {
    EXPECT_EQ(a.features.status, ScanStatus::kArmTouchesTorso) << a.features.reason;
    EXPECT_NE(a.features.reason.find("arm"), std::string::npos) << a.features.reason;
  } else {
    EXPECT_EQ(a.body.status, ScanStatus::kNotFacing) << a.body.reason;
  }
}

TEST(ScanFeatures, OneArmAgainstTheTorsoIsNamedBySide) {
  std::vector<Capsule> caps = Figure({});
  // Replace the right arm (the performer's right is -X) by one pressed against the torso.
  for (Capsule& c : caps)
    if (c.r == 0.045 && c.a.x() < 0) c = {{-0.17, 0, 1.42}, {-0.17, 0, 0.70}, 0.045};
  const Analysed a = Analyse(Rasterise(caps));
  ASSERT_EQ(a.body.status, ScanStatus::kOk) << a.body.reason;
  EXPECT_EQ(a.features.status, ScanStatus::kArmTouchesTorso) << a.features.reason;
  EXPECT_NE(a.features.reason.find("right"), std::string::npos) << a.features.reason;
}

TEST(ScanFeatures, HandTouchingTheThighIsNamed) {
  std::vector<Capsule> caps = Figure({});
  // The left forearm bends in so the hand rests on the left thigh.
  caps.push_back({{0.17 + 0.45 * std::sin(40 * kDeg), 0, 1.42 - 0.45 * std::cos(40 * kDeg)}, {0.15, 0, 0.80}, 0.045});
  const Analysed a = Analyse(Rasterise(caps));
  ASSERT_EQ(a.body.status, ScanStatus::kOk) << a.body.reason;
  EXPECT_EQ(a.features.status, ScanStatus::kArmTouchesTorso) << a.features.reason;
  EXPECT_NE(a.features.reason.find("left"), std::string::npos) << a.features.reason;
}

TEST(ScanFeatures, LegsTogetherAreNamed) {
  FigureOptions o;
  o.leg_deg = -5.5;  // legs converging: the knees and feet touch
  const Analysed a = Analyse(Rasterise(Figure(o)));
  ASSERT_EQ(a.body.status, ScanStatus::kOk) << a.body.reason;
  EXPECT_EQ(a.features.status, ScanStatus::kLegsTogether) << a.features.reason;
  EXPECT_NE(a.features.reason.find("together"), std::string::npos) << a.features.reason;
}

TEST(ScanFeatures, BadOptionsAndMasksAreRejected) {
  SilhouetteFeatureOptions o;
  o.min_crotch_height = 0.05;
  EXPECT_NE(o.Check(), "");
  EXPECT_THROW(FindSilhouetteFeatures(cv::Mat(10, 10, CV_8UC1, cv::Scalar(0)), o), InputError);
  EXPECT_THROW(FindSilhouetteFeatures(cv::Mat(10, 10, CV_32FC1, cv::Scalar(0))), InputError);
  ScanBodyOptions b;
  b.scan_facing = Eigen::Vector3d::UnitZ();
  EXPECT_NE(b.Check().find("scan_facing"), std::string::npos);
  OccupancyGrid bad;
  bad.grid = VoxelGrid::Over(CaptureVolume{}, 0.05);
  EXPECT_THROW(ExtractScanBody(bad), InputError);
}

}  // namespace
}  // namespace hullcap
