#include "icp/tracking_accuracy.h"

#include "common/atomic_file.h"
#include "common/input_error.h"
#include "skeleton/forward_kinematics.h"
#include "tests/support/synthetic_body.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <random>

namespace hullcap {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

TruthJoints TruthOf(const KinematicModel& m, const std::vector<Eigen::Isometry3d>& wj, int frame) {
  TruthJoints t;
  for (int i = 0; i < m.JointCount(); ++i) t[frame][m.name(i)] = wj[i].translation();
  t[frame]["HeadTop"] = BoneEndWorld(m, wj, m.Find("Head"));
  return t;
}

// A known error: the left elbow bent 5 degrees more moves only the left forearm's direction (by
// exactly 5 degrees) and the left hand's centre (by the forearm's length times the chord).
TEST(TrackingAccuracy, MeasuresAKnownError) {
  const SyntheticBody body = MakeSyntheticBody();
  const KinematicModel& m = body.model;
  std::mt19937 rng(8);
  const BodyPose truth = RandomPose(body, RandomPoseOptions{}, rng);
  BodyPose est = truth;
  const int elbow = m.Find("LeftForeArm");
  est.angles[elbow][0] += 5 * kDeg;
  TrackedFrame t;
  t.frame = 7;
  t.fit.status = FitStatus::kOk;
  t.fit.pose = est;
  t.fit.world_from_joint = ForwardKinematics(m, est);
  const TrackingAccuracy acc = CompareWithTruth(m, {t}, TruthOf(m, ForwardKinematics(m, truth), 7));
  EXPECT_EQ(acc.frames, 1);
  for (const SegmentAccuracy& s : acc.segments) {
    ASSERT_EQ(s.frames, 1) << s.label;
    if (s.label == "left forearm") {
      EXPECT_NEAR(s.direction_rmse_deg, 5.0, 1e-6);
    } else {
      EXPECT_NEAR(s.direction_rmse_deg, 0.0, 1e-5) << s.label;
    }
  }
  const double chord = 2 * m.bone_length(elbow) * std::sin(2.5 * kDeg);
  for (const JointAccuracy& j : acc.joints) {
    if (j.name == "LeftHand") {
      EXPECT_NEAR(j.mean_cm, 100 * chord, 1e-6);
    } else {
      EXPECT_NEAR(j.mean_cm, 0.0, 1e-6) << j.name;
    }
  }
  EXPECT_NEAR(acc.joint_centre_mean_cm, 100 * chord / m.JointCount(), 1e-6);
  // Failed frames and frames without truth are not compared.
  TrackedFrame failed = t;
  failed.fit.status = FitStatus::kFailed;
  EXPECT_EQ(CompareWithTruth(m, {failed}, TruthOf(m, ForwardKinematics(m, truth), 7)).frames, 0);
  EXPECT_EQ(CompareWithTruth(m, {t}, TruthOf(m, ForwardKinematics(m, truth), 8)).frames, 0);
}

TEST(TrackingAccuracy, ReadsTruthJointsAndNamesBadLines) {
  const std::string path = (std::filesystem::temp_directory_path() / "hullcap_truth_joints_test.csv").string();
  WriteFileAtomically(path, "frame,joint,x,y,z\n0,Hips,0.1,0.2,0.9\n1,Hips,0.1,0.25,0.9\n1,HeadTop,0,0,1.75\n");
  const TruthJoints t = LoadTruthJoints(path);
  ASSERT_EQ(t.size(), 2u);
  EXPECT_LT((t.at(1).at("Hips") - Eigen::Vector3d(0.1, 0.25, 0.9)).norm(), 1e-12);
  EXPECT_EQ(t.at(1).count("HeadTop"), 1u);
  WriteFileAtomically(path, "frame,joint,x,y,z\n0,Hips,0.1,zero,0.9\n");
  try {
    LoadTruthJoints(path);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("line 2"), std::string::npos) << e.what();
  }
  WriteFileAtomically(path, "joint,x\n");
  EXPECT_THROW(LoadTruthJoints(path), InputError);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace hullcap
