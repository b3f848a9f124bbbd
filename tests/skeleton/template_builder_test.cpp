// The template builder on simulated performers: accuracy of joints, bones and segments against the
// simulator's ground truth, the template file round trip, and every bad scan named.
#include "carve/hull_surface.h"
#include "rigs/input_error.h"
#include "skeleton/scan_picture.h"
#include "skeleton/template_builder.h"
#include "skeleton/template_io.h"
#include "tests/skeleton/scan_truth.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <cstdio>
#include <filesystem>

namespace hullcap {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

// Surface points as the carver gives them (the same ExtractSurface `hullcap carve` writes).
TemplateBuildResult Build(const testing::TrueScan& s) {
  const SurfaceCloud surface = ExtractSurface(s.hull);
  return BuildTemplateFromScan(s.hull, surface.points, surface.normals);
}

sim::SimPose ScanPose(const sim::Performer& p) { return sim::MotionPose(sim::Motion::kScanPose, p, 0); }

void PutOnFloor(const sim::Performer& p, sim::SimPose* pose) { pose->root_position.z() -= p.SoleHeight(*pose); }

class TemplateBuilderAccuracy : public ::testing::TestWithParam<std::pair<double, double>> {};

TEST_P(TemplateBuilderAccuracy, JointsBonesAndSegmentsMatchTheSimulator) {
  sim::PerformerOptions po;
  po.height = GetParam().first;
  po.build = GetParam().second;
  po.seed = 7;
  const sim::Performer performer(po);
  const testing::TrueScan scan = testing::MakeTrueScan(performer, ScanPose(performer));
  const TemplateBuildResult r = Build(scan);
  ASSERT_TRUE(r.ok()) << r.reason;
  EXPECT_EQ(r.body_template.Check(), "");
  const testing::TemplateAccuracy a = testing::CompareWithTruth(r.body_template, performer, scan);
  EXPECT_LE(a.joint_mean, 0.02);
  EXPECT_LE(a.joint_max, 0.04) << "worst joint " << HumanoidJointName(HumanoidJoint(a.worst_joint));
  EXPECT_LE(a.bone_mean, 0.01);
  EXPECT_GE(a.segment_correct, 0.95);
  EXPECT_LT(std::acos(r.body.forward.dot(Eigen::Vector3d(0, -1, 0))) / kDeg, 3.0);
  EXPECT_NEAR(r.height, po.height, 0.02);
  std::printf("height %.2f build %.1f: joints mean %.2f max %.2f cm, bones mean %.2f cm, segments %.1f %%\n", po.height,
              po.build, 100 * a.joint_mean, 100 * a.joint_max, 100 * a.bone_mean, 100 * a.segment_correct);

  // The template file keeps the skeleton and the segmentation.
  const std::string dir = ::testing::TempDir() + "/template_builder_test";
  std::filesystem::create_directories(dir);
  SaveTemplate(r.body_template, dir + "/template.json");
  const BodyTemplate back = LoadTemplate(dir + "/template.json");
  ASSERT_EQ(back.model.JointCount(), kHumanoidJointCount);
  for (int j = 0; j < kHumanoidJointCount; ++j)
    EXPECT_LT((back.model.joint(j).origin - r.body_template.model.joint(j).origin).norm(), 1e-4);
  ASSERT_EQ(back.surface.size(), r.body_template.surface.size());
  EXPECT_EQ(back.surface.segment, r.body_template.surface.segment);
  EXPECT_NEAR(back.provenance.voxel_size, 0.005, 1e-9);

  // The scan picture is a real PNG of the frontal view.
  SaveScanPicture(r, dir + "/scan.png");
  const cv::Mat png = cv::imread(dir + "/scan.png");
  ASSERT_FALSE(png.empty());
  EXPECT_EQ(png.rows, 2 * r.view.rows());
}

INSTANTIATE_TEST_SUITE_P(Bodies, TemplateBuilderAccuracy,
                         ::testing::Values(std::make_pair(1.62, 0.8), std::make_pair(1.90, 0.1)));

// Bad scans at 1 cm voxels (fast); each must be named.
TemplateBuildResult BuildPose(const sim::Performer& p, const sim::SimPose& pose) {
  return Build(testing::MakeTrueScan(p, pose, 0.01));
}

TEST(TemplateBuilderBadScans, ArmAgainstTorso) {
  const sim::Performer p(sim::PerformerOptions{});
  const TemplateBuildResult r = BuildPose(p, sim::MotionPose(sim::Motion::kArmAgainstTorso, p, 100));
  EXPECT_EQ(r.status, ScanStatus::kArmTouchesTorso) << ToString(r.status) << ": " << r.reason;
  EXPECT_NE(r.reason.find("arm"), std::string::npos) << r.reason;
}

TEST(TemplateBuilderBadScans, LegsTogether) {
  const sim::Performer p(sim::PerformerOptions{});
  sim::SimPose pose = ScanPose(p);
  // Thighs turned in 5 degrees (the left leg hangs along -Z at +X; +Y turns its foot towards -X).
  pose.local_rotation[int(sim::SimSegment::kLeftUpLeg)] = Eigen::Quaterniond(Eigen::AngleAxisd(5 * kDeg, Eigen::Vector3d::UnitY()));
  pose.local_rotation[int(sim::SimSegment::kRightUpLeg)] = Eigen::Quaterniond(Eigen::AngleAxisd(-5 * kDeg, Eigen::Vector3d::UnitY()));
  pose.local_rotation[int(sim::SimSegment::kLeftFoot)] = Eigen::Quaterniond::Identity();
  pose.local_rotation[int(sim::SimSegment::kRightFoot)] = Eigen::Quaterniond::Identity();
  PutOnFloor(p, &pose);
  const TemplateBuildResult r = BuildPose(p, pose);
  EXPECT_EQ(r.status, ScanStatus::kLegsTogether) << ToString(r.status) << ": " << r.reason;
  EXPECT_NE(r.reason.find("together"), std::string::npos) << r.reason;
}

TEST(TemplateBuilderBadScans, PerformerTurnedAway) {
  const sim::Performer p(sim::PerformerOptions{});
  for (double turn : {90.0, 180.0}) {
    sim::SimPose pose = ScanPose(p);
    pose.local_rotation[0] = Eigen::AngleAxisd(turn * kDeg, Eigen::Vector3d::UnitZ()) * pose.local_rotation[0];
    const TemplateBuildResult r = BuildPose(p, pose);
    EXPECT_EQ(r.status, ScanStatus::kNotFacing) << turn << ": " << ToString(r.status) << ": " << r.reason;
    EXPECT_NEAR(r.body.facing_error_deg, turn, 5) << turn;
  }
}

TEST(TemplateBuilderBadScans, HullCutAtTheVolumeEdge) {
  const sim::Performer p(sim::PerformerOptions{});
  sim::SimPose pose = ScanPose(p);
  pose.root_position.x() += 0.55;  // the left hand leaves the capture volume
  const TemplateBuildResult r = BuildPose(p, pose);
  EXPECT_EQ(r.status, ScanStatus::kTouchesBoundary) << ToString(r.status) << ": " << r.reason;
  EXPECT_NE(r.reason.find("+x"), std::string::npos) << r.reason;
}

TEST(TemplateBuilderBadScans, TwoPerformers) {
  sim::PerformerOptions second;
  second.height = 1.6;
  second.seed = 9;
  const sim::Performer a(sim::PerformerOptions{}), b(second);
  sim::SimPose pa = ScanPose(a), pb = ScanPose(b);
  pa.root_position.y() -= 0.4;
  pb.root_position.y() += 0.45;
  testing::TrueScan sa = testing::MakeTrueScan(a, pa, 0.01), sb = testing::MakeTrueScan(b, pb, 0.01);
  for (std::size_t i = 0; i < sa.hull.occupied.size(); ++i) sa.hull.occupied[i] |= sb.hull.occupied[i];
  const TemplateBuildResult r = Build(sa);
  EXPECT_EQ(r.status, ScanStatus::kTwoPeople) << ToString(r.status) << ": " << r.reason;
}

TEST(TemplateBuilderBadScans, EmptyHull) {
  OccupancyGrid g;
  g.grid = VoxelGrid::Over(CaptureVolume{}, 0.01);
  g.occupied.assign(std::size_t(g.grid.Count()), 0);
  const TemplateBuildResult r = BuildTemplateFromScan(g, {}, {});
  EXPECT_EQ(r.status, ScanStatus::kEmptyHull);
  EXPECT_NE(r.Summary().find("empty"), std::string::npos);
  // The picture of a failed scan still draws.
  EXPECT_FALSE(DrawScanPicture(r).empty());
}

TEST(TemplateBuilderBadScans, BadInputThrows) {
  OccupancyGrid g;
  g.grid = VoxelGrid::Over(CaptureVolume{}, 0.05);  // too coarse
  g.occupied.assign(std::size_t(g.grid.Count()), 0);
  EXPECT_THROW(BuildTemplateFromScan(g, {}, {}), InputError);
  g.grid = VoxelGrid::Over(CaptureVolume{}, 0.02);
  g.occupied.assign(std::size_t(g.grid.Count()), 0);
  EXPECT_THROW(BuildTemplateFromScan(g, {Eigen::Vector3f::Zero()}, {}), InputError);
  TemplateBuilderOptions o;
  o.ratios.knee_fraction = 1.5;
  EXPECT_NE(o.Check().find("ratios"), std::string::npos);
}

}  // namespace
}  // namespace hullcap
