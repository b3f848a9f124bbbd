#include "sim/bvh_clip.h"

#include "common/input_error.h"

#include <gtest/gtest.h>

#include <string>

namespace hullcap::sim {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

std::string DataDir() { return HULLCAP_MOCAP_TEST_DATA; }

// A small hierarchy: a root with 6 channels in an unusual order, a 3-channel joint, a 6-channel
// joint (position channels on a child) and end sites.
const char* kSmall =
    "HIERARCHY\n"                                                                   // 1
    "ROOT Hips\n"                                                                   // 2
    "{\n"                                                                           // 3
    "  OFFSET 0 0 0\n"                                                              // 4
    "  CHANNELS 6 Xposition Yposition Zposition Yrotation Xrotation Zrotation\n"    // 5
    "  JOINT Chest\n"                                                               // 6
    "  {\n"                                                                         // 7
    "    OFFSET 0 10 0\n"                                                           // 8
    "    CHANNELS 3 Xrotation Zrotation Yrotation\n"                                // 9
    "    End Site\n"                                                                // 10
    "    {\n"                                                                       // 11
    "      OFFSET 0 5 0\n"                                                          // 12
    "    }\n"                                                                       // 13
    "  }\n"                                                                         // 14
    "  JOINT Slider\n"                                                              // 15
    "  {\n"                                                                         // 16
    "    OFFSET 2 0 0\n"                                                            // 17
    "    CHANNELS 6 Zrotation Xposition Yposition Zposition Xrotation Yrotation\n"  // 18
    "    End Site\n"                                                                // 19
    "    {\n"                                                                       // 20
    "      OFFSET 1 0 0\n"                                                          // 21
    "    }\n"                                                                       // 22
    "  }\n"                                                                         // 23
    "}\n"                                                                           // 24
    "MOTION\n"                                                                      // 25
    "Frames: 2\n"                                                                   // 26
    "Frame Time: 0.04\n"                                                            // 27
    "1 2 3 0 0 0 0 0 0 0 4 5 6 0 0\n"                                               // 28
    "1 2 3 90 30 -20 45 10 -5 15 0.5 0 0 25 -35\n";                                 // 29

Eigen::Quaterniond R(const Eigen::Vector3d& axis, double deg) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(deg * kDeg, axis));
}

TEST(BvhClip, ParsesHierarchyChannelsAndFrames) {
  const BvhClip c = ParseBvh(kSmall, "small.bvh");
  ASSERT_EQ(c.joints.size(), 3u);
  EXPECT_EQ(c.joints[0].name, "Hips");
  EXPECT_EQ(c.joints[1].name, "Chest");
  EXPECT_EQ(c.joints[2].name, "Slider");
  EXPECT_EQ(c.joints[0].parent, -1);
  EXPECT_EQ(c.joints[1].parent, 0);
  EXPECT_EQ(c.joints[2].parent, 0);
  EXPECT_EQ(c.joints[1].offset, Eigen::Vector3d(0, 10, 0));
  EXPECT_EQ(c.joints[2].offset, Eigen::Vector3d(2, 0, 0));
  ASSERT_EQ(c.joints[0].channels.size(), 6u);
  EXPECT_EQ(c.joints[0].channels[3], BvhChannel::kYrotation);
  EXPECT_EQ(c.joints[1].channels[1], BvhChannel::kZrotation);
  EXPECT_EQ(c.joints[2].channels[0], BvhChannel::kZrotation);
  EXPECT_EQ(c.joints[0].first_channel, 0);
  EXPECT_EQ(c.joints[1].first_channel, 6);
  EXPECT_EQ(c.joints[2].first_channel, 9);
  EXPECT_EQ(c.channel_count, 15);
  EXPECT_TRUE(c.joints[1].has_end_site);
  EXPECT_EQ(c.joints[1].end_site, Eigen::Vector3d(0, 5, 0));
  EXPECT_EQ(c.frame_count, 2);
  EXPECT_DOUBLE_EQ(c.frame_time, 0.04);
  EXPECT_DOUBLE_EQ(c.Duration(), 0.04);
  ASSERT_EQ(c.values.size(), 30u);
  EXPECT_DOUBLE_EQ(c.values[15 + 3], 90.0);
  EXPECT_DOUBLE_EQ(c.values[29], -35.0);
  EXPECT_EQ(c.JointIndex("Slider"), 2);
  EXPECT_EQ(c.JointIndex("Nope"), -1);
}

TEST(BvhClip, ForwardKinematicsComposesChannelsInFileOrder) {
  const BvhClip c = ParseBvh(kSmall, "small.bvh");
  const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY(), Z = Eigen::Vector3d::UnitZ();
  // Zero pose: offsets only.
  const auto zero = BvhForwardKinematics(c, -1);
  EXPECT_EQ(zero[0].position, Eigen::Vector3d::Zero());
  EXPECT_EQ(zero[1].position, Eigen::Vector3d(0, 10, 0));
  EXPECT_EQ(zero[2].position, Eigen::Vector3d(2, 0, 0));
  // Frame 0: root translated, the slider's position channels replace its offset.
  const auto f0 = BvhForwardKinematics(c, 0);
  EXPECT_TRUE(f0[0].position.isApprox(Eigen::Vector3d(1, 2, 3)));
  EXPECT_TRUE(f0[1].position.isApprox(Eigen::Vector3d(1, 12, 3)));
  EXPECT_TRUE(f0[2].position.isApprox(Eigen::Vector3d(5, 7, 9)));
  // Frame 1: rotations in the listed order, each joint's own order.
  const auto f1 = BvhForwardKinematics(c, 1);
  const Eigen::Quaterniond root = R(Y, 90) * R(X, 30) * R(Z, -20);
  const Eigen::Quaterniond chest = root * R(X, 45) * R(Z, 10) * R(Y, -5);
  const Eigen::Quaterniond slider = root * R(Z, 15) * R(X, 25) * R(Y, -35);
  EXPECT_TRUE(f1[0].world_from_joint.isApprox(root, 1e-12));
  EXPECT_TRUE(f1[1].world_from_joint.isApprox(chest, 1e-12));
  EXPECT_TRUE(f1[2].world_from_joint.isApprox(slider, 1e-12));
  EXPECT_TRUE(f1[1].position.isApprox(Eigen::Vector3d(1, 2, 3) + root * Eigen::Vector3d(0, 10, 0), 1e-12));
  EXPECT_TRUE(f1[2].position.isApprox(Eigen::Vector3d(1, 2, 3) + root * Eigen::Vector3d(0.5, 0, 0), 1e-12));
  EXPECT_THROW(BvhForwardKinematics(c, 2), InputError);
}

// The error for a text, or "" when it parses.
std::string ErrorOf(const std::string& text) {
  try {
    ParseBvh(text, "broken.bvh");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

std::string Replace(std::string s, const std::string& from, const std::string& to) {
  const std::size_t at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return s.replace(at, from.size(), to);
}

TEST(BvhClip, MalformedFilesNameFileAndLine) {
  ASSERT_EQ(ErrorOf(kSmall), "");
  // Truncated motion data: the second frame is missing.
  const std::string small = kSmall;
  const std::string one_frame = small.substr(0, small.find("1 2 3 90"));
  std::string e = ErrorOf(one_frame);
  EXPECT_NE(e.find("broken.bvh"), std::string::npos) << e;
  EXPECT_NE(e.find("truncated motion data"), std::string::npos) << e;
  EXPECT_NE(e.find("1 present"), std::string::npos) << e;
  // A frame cut short in the middle of its line.
  e = ErrorOf(Replace(small, "25 -35\n", ""));
  EXPECT_NE(e.find("line 29"), std::string::npos) << e;
  EXPECT_NE(e.find("13 values"), std::string::npos) << e;
  // Wrong channel counts.
  e = ErrorOf(Replace(small, "CHANNELS 3 Xrotation", "CHANNELS 4 Xrotation"));
  EXPECT_NE(e.find("line 9"), std::string::npos) << e;
  EXPECT_NE(e.find("'Chest' has 4 channels"), std::string::npos) << e;
  e = ErrorOf(Replace(small, "CHANNELS 3 Xrotation Zrotation Yrotation", "CHANNELS 3 Xrotation Zrotation"));
  EXPECT_NE(e.find("line 10"), std::string::npos) << e;
  EXPECT_NE(e.find("channel 3 is 'End'"), std::string::npos) << e;
  e = ErrorOf(Replace(small, "Xrotation Zrotation Yrotation", "Xrotation Zrotation Xrotation"));
  EXPECT_NE(e.find("twice"), std::string::npos) << e;
  // Non-numeric values, in a frame and in an offset.
  e = ErrorOf(Replace(small, "90 30 -20", "90 3O -20"));
  EXPECT_NE(e.find("line 29"), std::string::npos) << e;
  EXPECT_NE(e.find("'3O' is not a number"), std::string::npos) << e;
  e = ErrorOf(Replace(small, "OFFSET 0 10 0", "OFFSET 0 ten 0"));
  EXPECT_NE(e.find("line 8"), std::string::npos) << e;
  // More frames than declared; a missing keyword; an empty file.
  e = ErrorOf(small + "1 2 3 0 0 0 0 0 0 0 4 5 6 0 0\n");
  EXPECT_NE(e.find("line 30"), std::string::npos) << e;
  e = ErrorOf(Replace(small, "Frame Time: 0.04", "Frame Tim: 0.04"));
  EXPECT_NE(e.find("line 27"), std::string::npos) << e;
  e = ErrorOf("");
  EXPECT_NE(e.find("unexpected end of file"), std::string::npos) << e;
  EXPECT_THROW(LoadBvh(DataDir() + "/no_such_file.bvh"), InputError);
}

TEST(BvhClip, ReadsTheShippedExcerpts) {
  const BvhClip cmu = LoadBvh(DataDir() + "/cmu_01_01_jump_excerpt.bvh");
  EXPECT_EQ(cmu.joints.size(), 31u);
  EXPECT_EQ(cmu.channel_count, 6 + 30 * 3);
  EXPECT_EQ(cmu.frame_count, 40);
  EXPECT_NEAR(cmu.frame_time, 1.0 / 30, 1e-6);
  EXPECT_EQ(cmu.joints[cmu.JointIndex("LeftUpLeg")].parent, cmu.JointIndex("LHipJoint"));
  EXPECT_TRUE(cmu.joints[cmu.JointIndex("Head")].has_end_site);
  EXPECT_TRUE(cmu.joints[cmu.JointIndex("LeftLeg")].offset.isApprox(Eigen::Vector3d(2.44811, -6.72613, 0)));
  const BvhClip cc = LoadBvh(DataDir() + "/cmu_02_01_walk_cc_excerpt.bvh");
  EXPECT_EQ(cc.joints[0].name, "RL_BoneRoot");
  EXPECT_EQ(cc.channel_count, 6 + (int(cc.joints.size()) - 1) * 3);
  EXPECT_EQ(cc.frame_count, 40);
  const BvhClip daz = LoadBvh(DataDir() + "/cmu_60_10_salsa_daz_excerpt.bvh");
  EXPECT_EQ(daz.joints[0].name, "hip");
  // DAZ joints rotate Z, X, Y.
  EXPECT_EQ(daz.joints[1].channels[1], BvhChannel::kXrotation);
  EXPECT_EQ(daz.frame_count, 40);
}

}  // namespace
}  // namespace hullcap::sim
