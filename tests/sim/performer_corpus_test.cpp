// The validation corpus and the scan pose as people hold it: the two parts are disjoint and
// deterministic, every body is valid and spans the stated ranges, and the scan-pose options move
// the joints they name.
#include "common/input_error.h"
#include "sim/motion.h"
#include "sim/performer.h"
#include "sim/performer_corpus.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

namespace hullcap::sim {
namespace {

TEST(PerformerCorpus, PartsAreDisjointDeterministicAndValid) {
  const std::vector<CorpusPerformer> tune = ValidationCorpus(CorpusSplit::kTune);
  const std::vector<CorpusPerformer> held = ValidationCorpus(CorpusSplit::kHeldOut);
  ASSERT_GE(tune.size(), 6u);
  ASSERT_GE(held.size(), 10u);
  std::set<std::string> names;
  std::set<std::uint32_t> seeds;
  double lo = 9, hi = 0, elbow_max = 0, arms_lo = 90, arms_hi = 0;
  for (const auto* part : {&tune, &held})
    for (const CorpusPerformer& c : *part) {
      EXPECT_TRUE(names.insert(c.name).second) << c.name;
      EXPECT_TRUE(seeds.insert(c.performer.seed).second) << c.name;
      EXPECT_EQ(c.performer.Check(), "") << c.name;
      EXPECT_EQ(c.scan_pose.Check(), "") << c.name;
      lo = std::min(lo, c.performer.height), hi = std::max(hi, c.performer.height);
      elbow_max = std::max(elbow_max, c.scan_pose.elbow_flexion_deg);
      arms_lo = std::min(arms_lo, c.scan_pose.arm_abduction_deg), arms_hi = std::max(arms_hi, c.scan_pose.arm_abduction_deg);
      EXPECT_FALSE(c.performer.proportions.IsDefault()) << c.name;
    }
  EXPECT_LE(lo, 1.55);
  EXPECT_GE(hi, 1.95);
  EXPECT_GE(elbow_max, 89.9);
  EXPECT_LE(arms_lo, 35);
  EXPECT_GE(arms_hi, 55);
  // Deterministic: the same bodies every time.
  const std::vector<CorpusPerformer> again = ValidationCorpus(CorpusSplit::kHeldOut);
  for (std::size_t i = 0; i < held.size(); ++i) {
    EXPECT_EQ(again[i].name, held[i].name);
    EXPECT_EQ(again[i].performer.height, held[i].performer.height);
    EXPECT_EQ(again[i].performer.proportions.forearm, held[i].performer.proportions.forearm);
    EXPECT_EQ(again[i].scan_pose.elbow_flexion_deg, held[i].scan_pose.elbow_flexion_deg);
  }
  EXPECT_EQ(FindCorpusPerformer("heldout-03").name, "heldout-03");
  EXPECT_THROW(FindCorpusPerformer("heldout-99"), InputError);
  EXPECT_THROW(ParseCorpusSplit("test"), InputError);
}

TEST(PerformerCorpus, ProportionsChangeTheBonesTheyName) {
  PerformerOptions base;
  PerformerOptions longer = base;
  longer.proportions.forearm = 1.15;
  const Performer a(base), b(longer);
  const double ratio = b.BoneLength(SimSegment::kLeftForeArm) / a.BoneLength(SimSegment::kLeftForeArm);
  // The forearm is 15 % longer before the body is rescaled to its height; the arm does not change
  // the height, so the rescale leaves it.
  EXPECT_NEAR(ratio, 1.15, 0.005);
  EXPECT_NEAR(b.BoneLength(SimSegment::kLeftUpLeg), a.BoneLength(SimSegment::kLeftUpLeg), 1e-9);
  PerformerOptions bad = base;
  bad.proportions.hip_width = 1.5;
  EXPECT_NE(bad.Check().find("proportions.hip_width"), std::string::npos);
  EXPECT_TRUE(base.proportions.IsDefault());
}

TEST(ScanPoseOptions, DefaultsAreTheIdealScanPoseAndOptionsMoveTheirJoints) {
  const Performer p{PerformerOptions{}};
  const PoseTruth ideal = p.Truth(MotionPose(Motion::kScanPose, p, 0));
  const PoseTruth same = p.Truth(ScanPoseWith(p, ScanPoseOptions{}));
  for (int s = 0; s < kSimSegmentCount; ++s) EXPECT_LT((ideal.joint_position[s] - same.joint_position[s]).norm(), 1e-12);
  // Elbows bent 90 degrees forward: the forearm points forward (-Y, the performer faces -Y).
  ScanPoseOptions bent;
  bent.elbow_flexion_deg = 90;
  const PoseTruth t = p.Truth(ScanPoseWith(p, bent));
  for (SimSegment fore : {SimSegment::kLeftForeArm, SimSegment::kRightForeArm}) {
    const Eigen::Vector3d d =
        (t.joint_position[int(fore) + 1] - t.joint_position[int(fore)]).normalized();
    EXPECT_LT(d.y(), -0.9) << SegmentName(fore);
  }
  // Turned: the whole body's heading changes by the angle.
  ScanPoseOptions turned;
  turned.turn_deg = 20;
  const PoseTruth r = p.Truth(ScanPoseWith(p, turned));
  const Eigen::Vector3d across0 = ideal.joint_position[int(SimSegment::kLeftUpLeg)] - ideal.joint_position[int(SimSegment::kRightUpLeg)];
  const Eigen::Vector3d across1 = r.joint_position[int(SimSegment::kLeftUpLeg)] - r.joint_position[int(SimSegment::kRightUpLeg)];
  const double deg = std::atan2(across0.x() * across1.y() - across0.y() * across1.x(), across0.dot(across1)) * 180 / M_PI;
  EXPECT_NEAR(deg, 20.0, 0.5);
  ScanPoseOptions bad;
  bad.elbow_flexion_deg = 170;
  EXPECT_NE(bad.Check().find("elbow_flexion_deg"), std::string::npos);
  EXPECT_THROW(ScanPoseWith(p, bad), InputError);
}

}  // namespace
}  // namespace hullcap::sim
