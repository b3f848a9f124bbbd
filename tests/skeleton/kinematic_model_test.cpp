#include "common/input_error.h"
#include "skeleton/humanoid.h"
#include "skeleton/kinematic_model.h"
#include "tests/support/synthetic_body.h"

#include <gtest/gtest.h>

#include <string>

namespace hullcap {
namespace {

std::vector<JointDefinition> TwoJoints() {
  JointDefinition a, b;
  a.name = "root";
  a.axes = "XYZ";
  a.bone_length = 0.2;
  b.name = "child";
  b.parent = 0;
  b.origin = Eigen::Vector3d(0, 0, 0.2);
  b.axes = "Y";
  b.bone_length = 0.3;
  return {a, b};
}

void ExpectRejected(std::vector<JointDefinition> joints, const std::string& needle) {
  try {
    KinematicModel::Build(joints, "test.json");
    FAIL() << "accepted a model that should fail with '" << needle << "'";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("test.json"), std::string::npos) << msg;
    EXPECT_NE(msg.find(needle), std::string::npos) << msg;
  }
}

TEST(KinematicModel, BuildsAndDerivesRelativeFrames) {
  const KinematicModel m = KinematicModel::Build(TwoJoints());
  ASSERT_EQ(m.JointCount(), 2);
  EXPECT_EQ(m.Find("child"), 1);
  EXPECT_EQ(m.Find("nope"), -1);
  EXPECT_EQ(m.children(0), std::vector<int>{1});
  EXPECT_TRUE(m.IsAncestor(0, 1));
  EXPECT_FALSE(m.IsAncestor(1, 0));
  EXPECT_LT((m.parent_from_fixed(1).translation() - Eigen::Vector3d(0, 0, 0.2)).norm(), 1e-15);
  EXPECT_EQ(m.DofCount(1), 1);
}

TEST(KinematicModel, RejectsBrokenDefinitionsNamingTheJoint) {
  ExpectRejected({}, "no joints");
  auto j = TwoJoints();
  j[1].name = "root";
  ExpectRejected(j, "used by another joint");
  j = TwoJoints();
  j[1].parent = 1;
  ExpectRejected(j, "'child'");
  j = TwoJoints();
  j[0].parent = 1;
  ExpectRejected(j, "no parent");
  j = TwoJoints();
  j[1].world_from_fixed(0, 0) = 2;
  ExpectRejected(j, "not a rotation");
  j = TwoJoints();
  j[1].world_from_fixed = -Eigen::Matrix3d::Identity();  // a reflection
  ExpectRejected(j, "not a rotation");
  j = TwoJoints();
  j[1].axes = "YY";
  ExpectRejected(j, "axes");
  j = TwoJoints();
  j[0].axes = "XY";
  ExpectRejected(j, "all three axes");
  j = TwoJoints();
  j[1].limits[0] = JointLimit{0.5, 0.1};
  ExpectRejected(j, "min > max");
  j = TwoJoints();
  j[1].bone_length = 0;
  ExpectRejected(j, "bone_length");
}

// The standard body: the paper's frame convention holds for every joint of the neutral pose.
TEST(Humanoid, FramesFollowTheBoneAndTheViewingDirection) {
  for (double facing : {0.0, 73.0, -150.0}) {
    SyntheticBodyOptions o;
    o.facing_deg = facing;
    const SyntheticBody body = MakeSyntheticBody(o);
    const KinematicModel& m = body.model;
    ASSERT_EQ(m.JointCount(), kHumanoidJointCount);
    const Eigen::Vector3d forward = body.landmarks.forward;
    for (int i = 0; i < m.JointCount(); ++i) {
      EXPECT_EQ(m.name(i), HumanoidJointName(HumanoidJoint(i)));
      if (i > 0) {
        EXPECT_LT(m.parent(i), i);
      }
      const Eigen::Matrix3d R = m.world_from_fixed_neutral(i).linear();
      EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
      const int child = HumanoidLayout()[i].primary_child;
      if (child >= 0) {
        const Eigen::Vector3d bone = m.joint(child).origin - m.joint(i).origin;
        EXPECT_NEAR(bone.norm(), m.bone_length(i), 1e-12) << m.name(i);
        EXPECT_LT((bone.normalized() - R.col(2)).norm(), 1e-12) << m.name(i);
      }
      if (m.name(i).find("Foot") == std::string::npos) {
        EXPECT_GT(R.col(0).dot(forward), 0.7) << m.name(i) << ": X must point where the performer looks";
      } else {
        EXPECT_GT(R.col(0).z(), 0.7) << m.name(i) << ": the foot's X is up";
      }
    }
    // Breadth-first order: every parent before its children.
    std::vector<int> rank(m.JointCount());
    for (int k = 0; k < m.JointCount(); ++k) rank[m.BreadthFirstOrder()[k]] = k;
    for (int i = 1; i < m.JointCount(); ++i) EXPECT_LT(rank[m.parent(i)], rank[i]);
  }
}

TEST(Humanoid, HingesAreSingleAxis) {
  const KinematicModel m = MakeSyntheticBody().model;
  for (const char* hinge : {"LeftForeArm", "RightForeArm", "LeftLeg", "RightLeg"}) EXPECT_EQ(m.DofCount(m.Find(hinge)), 1);
  for (const char* ball : {"LeftArm", "RightArm", "LeftUpLeg", "RightUpLeg", "Spine", "Neck"})
    EXPECT_EQ(m.DofCount(m.Find(ball)), 3);
}

TEST(Humanoid, RejectsDegenerateLandmarks) {
  HumanoidLandmarks lm = MakeSyntheticBody().landmarks;
  lm.joint_centre[int(HumanoidJoint::kLeftForeArm)] = lm.joint_centre[int(HumanoidJoint::kLeftArm)];
  try {
    BuildHumanoidModel(lm);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("LeftArm"), std::string::npos) << e.what();
  }
}

// A model's landmarks build the same model again (the way joints are moved: edit, build).
TEST(HumanoidModel, LandmarksOfRebuildTheModel) {
  const HumanoidLandmarks lm = MakeSyntheticBody().landmarks;
  const KinematicModel m = BuildHumanoidModel(lm);
  const KinematicModel again = BuildHumanoidModel(LandmarksOf(m, lm.forward, lm.up));
  for (int j = 0; j < kHumanoidJointCount; ++j) {
    EXPECT_LT((again.joint(j).origin - m.joint(j).origin).norm(), 1e-12) << m.name(j);
    EXPECT_NEAR(again.bone_length(j), m.bone_length(j), 1e-12) << m.name(j);
    EXPECT_LT((again.world_from_fixed_neutral(j).linear() - m.world_from_fixed_neutral(j).linear()).norm(), 1e-12);
  }
  EXPECT_THROW(LandmarksOf(KinematicModel(), lm.forward, lm.up), InputError);
}

}  // namespace
}  // namespace hullcap
