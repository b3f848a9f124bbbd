// The template builder on simulated performers: accuracy of joints, bones and segments against the
// simulator's ground truth, the template file round trip, and every bad scan named.
#include "carve/hull_surface.h"
#include "common/input_error.h"
#include "skeleton/scan/scan_picture.h"
#include "skeleton/scan/template_builder.h"
#include "skeleton/template_io.h"
#include "sim/performer_corpus.h"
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

// People stand with their elbows bent forward: invisible in a frontal silhouette, measured on the
// hull's 3D arm axis. Held-out corpus bodies, not the simulator's mean body.
TEST(TemplateBuilderRealPoses, ElbowsBentForwardNinetyDegrees) {
  for (const char* name : {"heldout-03", "tune-03"}) {
    const sim::CorpusPerformer c = sim::FindCorpusPerformer(name);
    ASSERT_EQ(c.scan_pose.elbow_flexion_deg, 90.0);
    const sim::Performer performer(c.performer);
    const testing::TrueScan scan = testing::MakeTrueScan(performer, sim::ScanPoseWith(performer, c.scan_pose), 0.005,
                                                         CaptureVolume{{-1.3, -1.3, 0.0}, {1.3, 1.3, 2.3}});
    const TemplateBuildResult r = Build(scan);
    ASSERT_TRUE(r.ok()) << name << ": " << r.reason;
    const testing::TemplateAccuracy a = testing::CompareWithTruth(r.body_template, performer, scan);
    for (HumanoidJoint j : {HumanoidJoint::kLeftForeArm, HumanoidJoint::kRightForeArm, HumanoidJoint::kLeftHand,
                            HumanoidJoint::kRightHand})
      EXPECT_LT(a.joint_error[int(j)], 0.025) << name << " " << HumanoidJointName(j);
    for (HumanoidJoint j : {HumanoidJoint::kLeftForeArm, HumanoidJoint::kRightForeArm})
      EXPECT_LT(a.bone_error[int(j)], 0.02) << name << " " << HumanoidJointName(j);
    for (int side = 0; side < 2; ++side) {
      EXPECT_GT(r.joints.arm_axis[side].bent_weight, 0.99) << name;
      EXPECT_NEAR(r.joints.arm_axis[side].bend.angle_deg, 90.0, 15.0) << name;
    }
    EXPECT_LE(a.joint_mean, 0.02) << name;
    // The elbows' hinge axes lie across the bend, square to both bones.
    const KinematicModel& m = r.body_template.model;
    for (HumanoidJoint j : {HumanoidJoint::kLeftForeArm, HumanoidJoint::kRightForeArm}) {
      const Eigen::Vector3d axis = m.world_from_fixed_neutral(int(j)).linear().col(1);
      const Eigen::Vector3d fore = m.world_from_fixed_neutral(int(j)).linear().col(2);
      const Eigen::Vector3d upper = m.world_from_fixed_neutral(m.parent(int(j))).linear().col(2);
      EXPECT_LT(std::abs(axis.dot(fore)), 1e-9) << name;
      EXPECT_LT(std::abs(axis.dot(upper)), 1e-6) << name;
    }
    std::printf("%s (elbows 90 deg forward): joints mean %.2f max %.2f cm, forearms %.2f / %.2f cm off\n", name,
                100 * a.joint_mean, 100 * a.joint_max, 100 * a.bone_error[int(HumanoidJoint::kLeftForeArm)],
                100 * a.bone_error[int(HumanoidJoint::kRightForeArm)]);
  }
}

// A forearm is measured on the performer's own arm, not as a share of the body's height: a long
// and a short forearm (x1.12 and x0.88 of the mean) come out different by more than half their
// true difference (the wrist is placed by the mean hand-to-forearm share of the elbow-to-tip
// length, so the hand takes its share of the difference).
TEST(TemplateBuilderRealPoses, LongAndShortForearmsAreMeasured) {
  double built[2], truth[2];
  int n = 0;
  for (double forearm : {0.88, 1.12}) {
    sim::PerformerOptions po;
    po.proportions.forearm = forearm;
    const sim::Performer performer(po);
    sim::ScanPoseOptions pose;
    pose.elbow_flexion_deg = 35;
    const testing::TrueScan scan = testing::MakeTrueScan(performer, sim::ScanPoseWith(performer, pose));
    const TemplateBuildResult r = Build(scan);
    ASSERT_TRUE(r.ok()) << r.reason;
    const testing::TemplateAccuracy a = testing::CompareWithTruth(r.body_template, performer, scan);
    EXPECT_LT(a.bone_error[int(HumanoidJoint::kLeftForeArm)], 0.02) << forearm;
    EXPECT_LT(a.bone_error[int(HumanoidJoint::kRightForeArm)], 0.02) << forearm;
    built[n] = r.body_template.model.bone_length(int(HumanoidJoint::kLeftForeArm));
    truth[n] = performer.BoneLength(sim::SimSegment::kLeftForeArm);
    ++n;
  }
  EXPECT_GT(built[1] - built[0], 0.5 * (truth[1] - truth[0]));
}

// A scan whose template would be implausible is refused with the reason: here the left forearm and
// hand are missing from the hull (a carving that lost them), so the left forearm would measure a
// few centimetres.
TEST(TemplateBuilderPlausibility, MissingForearmIsRefused) {
  const sim::Performer performer{sim::PerformerOptions{}};
  const sim::SimPose pose = ScanPose(performer);
  testing::TrueScan scan = testing::MakeTrueScan(performer, pose);
  const Eigen::Vector3d elbow = scan.truth.joint_position[int(sim::SimSegment::kLeftForeArm)];
  const Eigen::Vector3d tip = scan.truth.segment_end[int(sim::SimSegment::kLeftHand)];
  const VoxelGrid& g = scan.hull.grid;
  for (int k = 0; k < g.dims.z(); ++k)
    for (int j = 0; j < g.dims.y(); ++j)
      for (int i = 0; i < g.dims.x(); ++i) {
        const Eigen::Vector3d c = g.Centre(i, j, k);
        const double t = (c - elbow).dot(tip - elbow) / (tip - elbow).squaredNorm();
        if (t > 0.15 && t < 1.3 && (c - (elbow + t * (tip - elbow))).norm() < 0.07) scan.hull.occupied[std::size_t(g.Index(i, j, k))] = 0;
      }
  const TemplateBuildResult r = Build(scan);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status, ScanStatus::kImplausibleTemplate) << ToString(r.status) << ": " << r.reason;
  EXPECT_NE(r.reason.find("left forearm"), std::string::npos) << r.reason;
  EXPECT_NE(r.reason.find("scan again"), std::string::npos) << r.reason;
}

// Left and right that differ by more than 2 cm are never "ok" without a named warning.
TEST(TemplateBuilderPlausibility, UnequalSidesAreNamed) {
  const sim::Performer performer{sim::PerformerOptions{}};
  const testing::TrueScan scan = testing::MakeTrueScan(performer, ScanPose(performer));
  const TemplateBuildResult good = Build(scan);
  ASSERT_TRUE(good.ok()) << good.reason;
  EXPECT_FALSE(good.doubtful()) << good.Summary();
  TemplatePlausibilityOptions strict;
  strict.max_side_difference = 1e-4;  // any difference: the check must name the bones
  const TemplatePlausibility p = CheckTemplatePlausibility(good.body_template, good.height, scan.hull, strict);
  ASSERT_FALSE(p.findings.empty());
  bool named = false;
  for (const PlausibilityFinding& f : p.findings) named |= f.check == "left_right" && f.message.find("differ by") != std::string::npos;
  EXPECT_TRUE(named);
  EXPECT_FALSE(p.refused());
  // A joint moved out of the body is found.
  TemplatePlausibilityOptions o;
  BodyTemplate moved = good.body_template;
  std::vector<JointDefinition> defs;
  for (int j = 0; j < moved.model.JointCount(); ++j) defs.push_back(moved.model.joint(j));
  defs[int(HumanoidJoint::kLeftForeArm)].origin += Eigen::Vector3d(0.2, 0, 0);
  moved.model = KinematicModel::Build(defs, "test");
  const TemplatePlausibility q = CheckTemplatePlausibility(moved, good.height, scan.hull, o);
  bool outside = false;
  for (const PlausibilityFinding& f : q.findings) outside |= f.check == "joint_outside_hull" && f.refused;
  EXPECT_TRUE(outside);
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
