#include "common/input_error.h"
#include "skeleton/body_pose.h"
#include "skeleton/forward_kinematics.h"
#include "skeleton/joint_rotation.h"
#include "tests/support/synthetic_body.h"

#include <gtest/gtest.h>

#include <random>

namespace hullcap {
namespace {

// A second implementation: the paper's eq. 1 as a product of homogeneous 4x4 matrices along the
// path from the root, M_R(i) * M_B(i) per joint.
Eigen::Matrix4d PaperChainProduct(const KinematicModel& m, const BodyPose& pose, int i) {
  std::vector<int> path;
  for (int j = i; j >= 0; j = m.parent(j)) path.insert(path.begin(), j);
  Eigen::Matrix4d P = Eigen::Matrix4d::Identity();
  for (int j : path) {
    Eigen::Matrix4d MR = m.parent_from_fixed(j).matrix();
    if (j == 0) MR.block<3, 1>(0, 3) = pose.root_position;
    Eigen::Matrix4d MB = Eigen::Matrix4d::Identity();
    MB.block<3, 3>(0, 0) = RotationFromAngles(m.axes(j), pose.angles[j]);
    P = P * MR * MB;
  }
  return P;
}

class ForwardKinematicsTest : public ::testing::Test {
 protected:
  SyntheticBody body = MakeSyntheticBody();
  std::mt19937 rng{5};
  RandomPoseOptions wide = [] {
    RandomPoseOptions o;
    o.max_root_turn_deg = 180;
    o.max_joint_deg = 90;
    o.min_hinge_deg = 0;
    o.max_hinge_deg = 150;
    return o;
  }();
};

TEST_F(ForwardKinematicsTest, NeutralPoseIsTheModelsPlacement) {
  const auto wj = ForwardKinematics(body.model, NeutralPose(body.model));
  for (int i = 0; i < body.model.JointCount(); ++i)
    EXPECT_LT((wj[i].matrix() - body.model.world_from_fixed_neutral(i).matrix()).norm(), 1e-12);
}

TEST_F(ForwardKinematicsTest, AgreesWithThePapersChainProduct) {
  for (int t = 0; t < 50; ++t) {
    const BodyPose pose = RandomPose(body, wide, rng);
    const auto wj = ForwardKinematics(body.model, pose);
    for (int i = 0; i < body.model.JointCount(); ++i)
      EXPECT_LT((wj[i].matrix() - PaperChainProduct(body.model, pose, i)).norm(), 1e-12);
  }
}

TEST_F(ForwardKinematicsTest, PreservesBoneLengthsAndJointDistances) {
  const KinematicModel& m = body.model;
  for (int t = 0; t < 50; ++t) {
    const auto wj = ForwardKinematics(m, RandomPose(body, wide, rng));
    for (int i = 1; i < m.JointCount(); ++i) {
      const double neutral = (m.joint(i).origin - m.joint(m.parent(i)).origin).norm();
      EXPECT_NEAR((wj[i].translation() - wj[m.parent(i)].translation()).norm(), neutral, 1e-12);
      EXPECT_NEAR((BoneEndWorld(m, wj, i) - wj[i].translation()).norm(), m.bone_length(i), 1e-12);
    }
    // A child on its parent's bone sits exactly at the parent's bone end.
    const int fore = m.Find("LeftForeArm");
    EXPECT_LT((BoneEndWorld(m, wj, m.parent(fore)) - wj[fore].translation()).norm(), 1e-12);
  }
}

// Composition: turning and moving the root moves every joint rigidly; turning joint i moves only its
// subtree, rigidly about joint i's centre.
TEST_F(ForwardKinematicsTest, ComposesRigidlyDownTheTree) {
  const KinematicModel& m = body.model;
  const BodyPose pose = RandomPose(body, wide, rng);
  const auto wj = ForwardKinematics(m, pose);
  const int elbow = m.Find("RightForeArm");
  BodyPose moved = pose;
  moved.angles[elbow][0] += 0.3;
  const auto wm = ForwardKinematics(m, moved);
  const Eigen::Isometry3d delta = wm[elbow] * wj[elbow].inverse(Eigen::Isometry);
  EXPECT_LT((delta * wj[elbow].translation() - wj[elbow].translation()).norm(), 1e-12);
  EXPECT_NEAR(Eigen::AngleAxisd(delta.linear()).angle(), 0.3, 1e-12);
  for (int i = 0; i < m.JointCount(); ++i) {
    const bool in_subtree = i == elbow || m.IsAncestor(elbow, i);
    if (in_subtree) {
      EXPECT_LT(((delta * wj[i]).matrix() - wm[i].matrix()).norm(), 1e-12) << m.name(i);
    } else {
      EXPECT_LT((wj[i].matrix() - wm[i].matrix()).norm(), 1e-15) << m.name(i);
    }
  }
}

TEST_F(ForwardKinematicsTest, WorldRotationsInvertForwardKinematics) {
  const KinematicModel& m = body.model;
  for (int t = 0; t < 50; ++t) {
    const BodyPose pose = RandomPose(body, wide, rng);
    const auto wj = ForwardKinematics(m, pose);
    std::vector<Eigen::Matrix3d> R(m.JointCount());
    for (int i = 0; i < m.JointCount(); ++i) R[i] = wj[i].linear();
    const BodyPose back = PoseFromWorldRotations(m, pose.root_position, R);
    const auto wb = ForwardKinematics(m, back);
    for (int i = 0; i < m.JointCount(); ++i) EXPECT_LT((wb[i].matrix() - wj[i].matrix()).norm(), 1e-9) << m.name(i);
  }
}

TEST_F(ForwardKinematicsTest, LimitsAreCheckedAndClamped) {
  const KinematicModel& m = body.model;
  BodyPose pose = NeutralPose(m);
  EXPECT_TRUE(WithinLimits(m, pose));
  const int knee = m.Find("LeftLeg");
  pose.angles[knee][0] = 0.5;  // hyperextended knee, beyond the +10 degree limit
  std::string why;
  EXPECT_FALSE(WithinLimits(m, pose, 1e-9, &why));
  EXPECT_NE(why.find("LeftLeg"), std::string::npos);
  EXPECT_EQ(ClampToLimits(m, &pose), 1);
  EXPECT_NEAR(pose.angles[knee][0], m.joint(knee).limits[0].max, 1e-15);
  EXPECT_TRUE(WithinLimits(m, pose));
}

TEST_F(ForwardKinematicsTest, PoseMustFitTheModel) {
  BodyPose pose = NeutralPose(body.model);
  pose.angles[body.model.Find("LeftLeg")][1] = 0.1;  // a knee has one axis only
  EXPECT_THROW(CheckPoseFitsModel(body.model, pose, "pose"), InputError);
  pose = NeutralPose(body.model);
  pose.angles.pop_back();
  EXPECT_THROW(CheckPoseFitsModel(body.model, pose, "pose"), InputError);
}

}  // namespace
}  // namespace hullcap
