// Functional joint centres: a template whose elbow, knee and hip are deliberately misplaced is
// corrected by a short simulated range-of-motion trial (the simulator's true hulls), towards the
// simulator's true joint centres; a trial that does not move a joint leaves it.
#include "carve/hull_surface.h"
#include "icp/functional/functional_joints.h"
#include "common/input_error.h"
#include "skeleton/humanoid.h"
#include "tests/skeleton/scan_truth.h"

#include <gtest/gtest.h>

#include <cstdio>

namespace hullcap {
namespace {

using J = HumanoidJoint;

BodyTemplate WithMovedJoints(const BodyTemplate& t, const std::vector<std::pair<J, Eigen::Vector3d>>& moves) {
  HumanoidLandmarks lm = LandmarksOf(t.model, t.forward, t.up);
  for (const auto& [j, d] : moves) lm.joint_centre[std::size_t(j)] += d;
  lm.joint_centre[0] = 0.5 * (lm.joint_centre[int(J::kLeftUpLeg)] + lm.joint_centre[int(J::kRightUpLeg)]);
  BodyTemplate out = t;
  out.model = BuildHumanoidModel(lm);
  return out;
}

std::vector<TrialFrame> Trial(const sim::Performer& p, int count, int step) {
  std::vector<TrialFrame> frames;
  for (int f = 0; f < count; ++f) {
    const sim::SimPose pose = sim::MotionPose(sim::Motion::kRangeOfMotion, p, f * step);
    OccupancyGrid occ;
    occ.grid = VoxelGrid::Over(CaptureVolume{}, 0.01);
    occ.occupied = sim::TrueOccupancy(p.PosedMesh(pose), occ.grid);
    const SurfaceCloud s = ExtractSurface(occ);
    frames.push_back({f * step, s.points, s.normals});
  }
  return frames;
}

// The default performer's scan (its true hull and joints) and the template built from it.
struct DefaultScan {
  testing::TrueScan scan;
  TemplateBuildResult built;
};
DefaultScan ScanOf(const sim::Performer& performer) {
  DefaultScan d{testing::MakeTrueScan(performer, sim::MotionPose(sim::Motion::kScanPose, performer, 0)), {}};
  const SurfaceCloud surface = ExtractSurface(d.scan.hull);
  d.built = BuildTemplateFromScan(d.scan.hull, surface.points, surface.normals);
  return d;
}

TEST(FunctionalJoints, MisplacedJointsMoveTowardsTheTruth) {
  const sim::Performer performer{sim::PerformerOptions{}};
  const DefaultScan d = ScanOf(performer);
  const testing::TrueScan& scan = d.scan;
  const TemplateBuildResult& built = d.built;
  ASSERT_TRUE(built.ok()) << built.reason;
  // The seed: left elbow 3 cm down its arm, right knee 3 cm up its thigh, left hip 2.5 cm high (the
  // hinges moved across their axes: a hinge does not show where along its axis its centre is).
  const BodyTemplate seed =
      WithMovedJoints(built.body_template, {{J::kLeftForeArm, Eigen::Vector3d(0, 0, -0.03)},
                                            {J::kRightLeg, Eigen::Vector3d(0, 0, 0.03)},
                                            {J::kLeftUpLeg, Eigen::Vector3d(0, 0, 0.025)}});
  const std::vector<TrialFrame> trial = Trial(performer, 30, 6);
  const FunctionalJointResult r = RefineJointCentres(seed, trial);
  std::printf("%s", r.Summary().c_str());
  EXPECT_GE(r.frames_fitted, 20);
  auto truth = [&](J j) { return scan.truth.joint_position[int(testing::SimSegmentOf(int(j)))]; };
  for (J j : {J::kLeftForeArm, J::kRightLeg, J::kLeftUpLeg}) {
    // A hinge's centre is found across its axis only (the template's Y axis of the joint's frame).
    const bool hinge = j != J::kLeftUpLeg;
    const Eigen::Vector3d axis = seed.model.world_from_fixed_neutral(int(j)).linear().col(1);
    auto across = [&](const Eigen::Vector3d& e) { return hinge ? (e - axis * axis.dot(e)).norm() : e.norm(); };
    const double before = across(seed.model.joint(int(j)).origin - truth(j));
    const double after = across(r.body_template.model.joint(int(j)).origin - truth(j));
    std::printf("%s: %.2f -> %.2f cm from the true centre%s\n", HumanoidJointName(j), 100 * before, 100 * after,
                hinge ? " (across the hinge's axis)" : "");
    EXPECT_LT(after, 0.5 * before) << HumanoidJointName(j);
    EXPECT_LT(after, 0.015) << HumanoidJointName(j);
  }
  for (const FunctionalJoint& f : r.joints)
    if (f.moved) {
      EXPECT_LE(f.rms_after, f.rms_before + 1e-9) << f.name;
    }
  EXPECT_EQ(r.body_template.Check(), "");
  EXPECT_GE(r.inlier_after, r.inlier_before - 0.01);
}

// A hip's position across the body is the scan's: the trial moves it up, down, forwards and back only
// (and may move it across when told to); elbows and knees keep their place along the hinge's axis; a
// standard error allowed below what the trial can reach leaves every joint where it was.
TEST(FunctionalJoints, HipsKeepTheScansWidthHingesTheirAxisAndNoisyDirectionsAreHeld) {
  const sim::Performer performer{sim::PerformerOptions{}};
  const DefaultScan d = ScanOf(performer);
  const testing::TrueScan& scan = d.scan;
  const TemplateBuildResult& built = d.built;
  ASSERT_TRUE(built.ok()) << built.reason;
  const Eigen::Vector3d across = built.body_template.up.cross(built.body_template.forward).normalized();
  const BodyTemplate seed = WithMovedJoints(built.body_template, {{J::kLeftUpLeg, 0.02 * across + Eigen::Vector3d(0, 0, 0.025)}});
  const std::vector<TrialFrame> trial = Trial(performer, 20, 9);
  const int hip = int(J::kLeftUpLeg);
  const Eigen::Vector3d truth = scan.truth.joint_position[int(testing::SimSegmentOf(hip))];
  const Eigen::Vector3d before = seed.model.joint(hip).origin;

  const FunctionalJointResult r = RefineJointCentres(seed, trial);
  const Eigen::Vector3d after = r.body_template.model.joint(hip).origin;
  EXPECT_NEAR(across.dot(after), across.dot(before), 1e-9);  // across the body: the scan's
  auto along = [&](const Eigen::Vector3d& e) { return (e - across * across.dot(e)).norm(); };
  EXPECT_LT(along(after - truth), 0.5 * along(before - truth));  // the rest: towards the truth
  EXPECT_LT(along(after - truth), 0.015);

  // Elbows and knees move only across their hinge's axis.
  for (J j : {J::kLeftForeArm, J::kRightForeArm, J::kLeftLeg, J::kRightLeg}) {
    const KinematicModel& km = seed.model;
    ASSERT_EQ(km.DofCount(int(j)), 1) << HumanoidJointName(j);
    const Eigen::Vector3d axis = km.world_from_fixed_neutral(int(j)).linear().col(km.axes(int(j))[0] - 'X');
    EXPECT_NEAR(axis.dot(r.body_template.model.joint(int(j)).origin - km.joint(int(j)).origin), 0.0, 1e-9)
        << HumanoidJointName(j);
  }

  FunctionalJointOptions free_hips;
  free_hips.hip_width_from_scan = false;
  const FunctionalJointResult f = RefineJointCentres(seed, trial, free_hips);
  EXPECT_GT(std::abs(across.dot(f.body_template.model.joint(hip).origin - before)), 0.002);

  FunctionalJointOptions exacting;
  exacting.max_standard_error = 1e-6;  // metres: no trial fixes a centre that well
  const FunctionalJointResult held = RefineJointCentres(seed, trial, exacting);
  for (const FunctionalJoint& j : held.joints) {
    EXPECT_FALSE(j.moved) << j.name;
    EXPECT_EQ(j.determined_axes, 0) << j.name;
  }
  for (int j = 0; j < kHumanoidJointCount; ++j)
    EXPECT_EQ(held.body_template.model.joint(j).origin, seed.model.joint(j).origin) << j;
  FunctionalJointOptions bad;
  bad.max_standard_error = 0;
  EXPECT_NE(bad.Check().find("max_standard_error"), std::string::npos);
}

TEST(FunctionalJoints, StillTrialKeepsTheTemplate) {
  const sim::Performer performer{sim::PerformerOptions{}};
  const DefaultScan d = ScanOf(performer);
  const TemplateBuildResult& built = d.built;
  ASSERT_TRUE(built.ok()) << built.reason;
  std::vector<TrialFrame> still;
  OccupancyGrid occ;
  occ.grid = VoxelGrid::Over(CaptureVolume{}, 0.01);
  occ.occupied = sim::TrueOccupancy(performer.PosedMesh(sim::MotionPose(sim::Motion::kScanPose, performer, 0)), occ.grid);
  const SurfaceCloud s = ExtractSurface(occ);
  for (int f = 0; f < 10; ++f) still.push_back({f, s.points, s.normals});
  const FunctionalJointResult r = RefineJointCentres(built.body_template, still);
  for (const FunctionalJoint& f : r.joints) {
    EXPECT_FALSE(f.moved) << f.name;
    EXPECT_FALSE(f.note.empty()) << f.name;
  }
  for (int j = 0; j < kHumanoidJointCount; ++j)
    EXPECT_EQ(r.body_template.model.joint(j).origin, built.body_template.model.joint(j).origin);
  FunctionalJointOptions bad;
  bad.min_frames = 1;
  EXPECT_THROW(RefineJointCentres(built.body_template, still, bad), InputError);
}

}  // namespace
}  // namespace hullcap
