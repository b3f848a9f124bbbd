// The streamed rig is the export's rig (names, hierarchy, world positions), and the sender's
// datagrams reach a UDP socket and decode to what was sent.
#include "studio_app/stream/skeleton_stream_rig.h"
#include "studio_app/stream/skeleton_stream_sender.h"

#include "common/input_error.h"
#include "skeleton/forward_kinematics.h"
#include "studio_app/export/bone_frames.h"
#include "studio_app/export/export_rig.h"
#include "studio_app/export/tracked_clip.h"
#include "tests/support/synthetic_body.h"

#include "tests/stream/udp_receiver.h"

#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <random>

namespace hullcap::stream {
namespace {

using Receiver = testing::UdpReceiver;

struct Fixture {
  SyntheticBody body = MakeSyntheticBody();
  std::vector<std::vector<Eigen::Isometry3d>> poses;
  Fixture() {
    std::mt19937 rng(4);
    for (int i = 0; i < 5; ++i) poses.push_back(ForwardKinematics(body.model, RandomPose(body, RandomPoseOptions{}, rng)));
  }
};

TEST(SkeletonStreamRig, IsTheExportRigWithItsWorldPositions) {
  const Fixture fx;
  for (const char* names : {"hullcap", "mixamo"}) {
    StreamRigOptions o;
    o.names = names;
    const SkeletonStreamRig rig(fx.body.model, 30, o);
    const SkeletonDescription& d = rig.description();
    // The export rig of the same clip: BVH/FBX joint names and hierarchy.
    exporting::AnimationClip clip = exporting::TrackedClipSkeleton(fx.body.model, 30);
    for (std::size_t i = 0; i < fx.poses.size(); ++i)
      clip.frames.push_back(exporting::TrackedClipFrame(fx.body.model, int(i), fx.poses[i]));
    const exporting::ExportRig er = exporting::MakeExportRig(clip, exporting::RestPose::kTPose, names);
    ASSERT_EQ(d.joints.size(), er.clip.joints.size());
    EXPECT_EQ(d.joints.size(), 21u);  // 17 tracked joints, clavicles and toes
    for (std::size_t j = 0; j < d.joints.size(); ++j) {
      EXPECT_EQ(d.joints[j].name, er.clip.joints[j].name);
      EXPECT_EQ(d.joints[j].parent, er.clip.joints[j].parent);
    }
    EXPECT_LE(EncodeSkeletonDescription(d, 0).size(), kMaxDatagramBytes);
    const std::vector<Eigen::Matrix3d> rest_frames = exporting::BoneRestFrames(er.clip);
    for (std::size_t i = 0; i < fx.poses.size(); ++i) {
      const SkeletonFrame f = rig.Pose(int(i), 0, FrameStatus::kOk, fx.poses[i]);
      ASSERT_EQ(f.joints.size(), d.joints.size());
      const std::vector<Eigen::Vector3d> p = er.clip.JointPositions(er.clip.frames[i]);
      const std::vector<Eigen::Matrix3d> R = exporting::BoneFramesAt(er.clip.frames[i], rest_frames);
      for (std::size_t j = 0; j < p.size(); ++j) {
        EXPECT_LT((f.joints[j].position.cast<double>() - p[j]).norm(), 1e-5) << d.joints[j].name;
        EXPECT_LT((f.joints[j].rotation.toRotationMatrix().cast<double>() - R[j]).norm(), 1e-5) << d.joints[j].name;
      }
      // The tracked joints are where the tracker put them (forward kinematics), whatever the rest pose.
      const exporting::JointNameProfile profile = exporting::LoadJointNameProfile(names);
      for (int k = 0; k < fx.body.model.JointCount(); ++k) {
        const int j = er.clip.Find(profile.joints.at(fx.body.model.name(k)));
        ASSERT_GE(j, 0) << fx.body.model.name(k);
        EXPECT_LT((f.joints[std::size_t(j)].position.cast<double>() - fx.poses[i][std::size_t(k)].translation()).norm(), 1e-5);
      }
    }
  }
}

TEST(SkeletonStreamRig, DescriptionRestIsConsistentAndFailedFramesHaveNoJoints) {
  const Fixture fx;
  const SkeletonStreamRig rig(fx.body.model, 25);
  const SkeletonDescription& d = rig.description();
  EXPECT_EQ(d.fps, 25.f);
  EXPECT_NE(d.skeleton_id, 0u);
  EXPECT_EQ(SkeletonStreamRig(fx.body.model, 25).description().skeleton_id, d.skeleton_id);
  StreamRigOptions apose;
  apose.rest = "apose";
  EXPECT_NE(SkeletonStreamRig(fx.body.model, 25, apose).description().skeleton_id, d.skeleton_id);
  // The rest frame's +Y points along the bone to the first child.
  for (std::size_t j = 1; j < d.joints.size(); ++j) {
    const int p = d.joints[j].parent;
    bool first_child = true;
    for (std::size_t k = 1; k < j; ++k) first_child &= d.joints[k].parent != p;
    if (!first_child) continue;
    const Eigen::Vector3f y = d.joints[std::size_t(p)].rest_rotation * Eigen::Vector3f::UnitY();
    EXPECT_GT(y.dot(d.joints[j].rest_offset.normalized()), 0.999f) << d.joints[std::size_t(p)].name;
    EXPECT_NEAR(d.joints[std::size_t(p)].bone_length, d.joints[j].rest_offset.norm(), 1e-5) << d.joints[std::size_t(p)].name;
  }
  FrameFit failed;
  failed.status = FitStatus::kFailed;
  const SkeletonFrame f = rig.Frame(7, 123, failed);
  EXPECT_EQ(f.status, FrameStatus::kFailed);
  EXPECT_TRUE(f.joints.empty());
  EXPECT_THROW(rig.Pose(7, 0, FrameStatus::kOk, {}), InputError);
  StreamRigOptions bad;
  bad.names = "nonsense";
  EXPECT_NE(bad.Check().find("nonsense"), std::string::npos) << bad.Check();
}

TEST(SkeletonStreamSender, DatagramsReachASocketAndDecode) {
  const Fixture fx;
  const SkeletonStreamRig rig(fx.body.model, 30);
  Receiver rx;
  SenderOptions o;
  o.port = rx.port();
  SkeletonStreamSender sender(o, rig.description());
  EXPECT_EQ(sender.target(), "127.0.0.1:" + std::to_string(rx.port()));
  for (std::size_t i = 0; i < fx.poses.size(); ++i) sender.Send(rig.Pose(int(i), std::int64_t(i) * 1000, FrameStatus::kOk, fx.poses[i]));
  FrameFit failed;
  sender.Send(rig.Frame(99, 0, failed));
  EXPECT_EQ(sender.stats().frames, fx.poses.size() + 1);
  EXPECT_EQ(sender.stats().descriptions, 1u);  // the frames took less than a second
  EXPECT_EQ(sender.stats().dropped + sender.stats().failed, 0u);

  const std::vector<std::uint8_t> first = rx.Next();
  ASSERT_FALSE(first.empty());
  const SkeletonDescription d = DecodeSkeletonDescription(first.data(), first.size());
  EXPECT_EQ(d.skeleton_id, rig.description().skeleton_id);
  ASSERT_EQ(d.joints.size(), rig.description().joints.size());
  std::uint32_t last_sequence = DecodeMessageHeader(first.data(), first.size()).sequence;
  for (std::size_t i = 0; i < fx.poses.size(); ++i) {
    const std::vector<std::uint8_t> b = rx.Next();
    ASSERT_FALSE(b.empty()) << "frame " << i << " never arrived";
    EXPECT_EQ(DecodeMessageHeader(b.data(), b.size()).sequence, ++last_sequence);
    const SkeletonFrame f = DecodeSkeletonFrame(b.data(), b.size());
    EXPECT_EQ(f.frame, i);
    EXPECT_EQ(f.timestamp_ns, std::int64_t(i) * 1000);
    EXPECT_EQ(f.skeleton_id, d.skeleton_id);
    const SkeletonFrame sent = rig.Pose(int(i), 0, FrameStatus::kOk, fx.poses[i]);
    ASSERT_EQ(f.joints.size(), sent.joints.size());
    for (std::size_t j = 0; j < f.joints.size(); ++j) EXPECT_EQ(f.joints[j].position, sent.joints[j].position);
  }
  const std::vector<std::uint8_t> b = rx.Next();
  ASSERT_FALSE(b.empty());
  EXPECT_EQ(DecodeSkeletonFrame(b.data(), b.size()).status, FrameStatus::kFailed);
}

TEST(SkeletonStreamSender, NeverBlocksOnAClientThatDoesNotRead) {
  const Fixture fx;
  const SkeletonStreamRig rig(fx.body.model, 30);
  Receiver rx;  // never read
  SenderOptions o;
  o.port = rx.port();
  SkeletonStreamSender sender(o, rig.description());
  const SkeletonFrame f = rig.Pose(0, 0, FrameStatus::kOk, fx.poses[0]);
  for (int i = 0; i < 20000; ++i) sender.Send(f);  // far more than any socket buffer holds
  EXPECT_EQ(sender.stats().frames + sender.stats().dropped + sender.stats().failed, 20000u);
}

TEST(SkeletonStreamSender, OptionsAndTargetsAreCheckedWithSentences) {
  SenderOptions o;
  EXPECT_EQ(o.Check(), "");
  o.port = 0;
  EXPECT_NE(o.Check().find("port"), std::string::npos);
  o = SenderOptions{};
  o.description_interval_s = 0;
  EXPECT_NE(o.Check().find("description_interval_s"), std::string::npos);
  ParseStreamTarget("192.168.1.20:9000", &o);
  EXPECT_EQ(o.host, "192.168.1.20");
  EXPECT_EQ(o.port, 9000);
  ParseStreamTarget("[::1]:9001", &o);
  EXPECT_EQ(o.host, "::1");
  EXPECT_EQ(o.port, 9001);
  for (const char* bad : {"localhost", ":9000", "host:", "host:70000", "host:12x"}) {
    try {
      ParseStreamTarget(bad, &o);
      ADD_FAILURE() << bad << " was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
    }
  }
  const Fixture fx;
  SenderOptions unknown;
  unknown.host = "no-such-host.invalid";
  try {
    SkeletonStreamSender s(unknown, SkeletonStreamRig(fx.body.model, 30).description());
    ADD_FAILURE() << "an unknown host was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no-such-host.invalid"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("14747"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace hullcap::stream
