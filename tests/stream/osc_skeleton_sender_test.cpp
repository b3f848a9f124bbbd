// The OSC form of the skeleton stream: bundles received by a liblo server hold the frame message
// and one message per joint with what was sent, split so that no bundle passes 1400 bytes; a failed
// frame carries no joints; joint names with characters OSC reserves are refused.
#include "studio_app/stream/osc_skeleton_sender.h"
#include "studio_app/stream/skeleton_stream_rig.h"

#include "common/input_error.h"
#include "skeleton/forward_kinematics.h"
#include "tests/support/synthetic_body.h"
#include "tests/support/osc_args.h"

#include <gtest/gtest.h>
#include <lo/lo.h>

#include <map>
#include <random>
#include <string>
#include <vector>

namespace hullcap::stream {
namespace {

struct Received {
  std::string path;
  std::string types;
  std::vector<double> values;  // every argument as a number
};

int Collect(const char* path, const char* types, lo_arg** argv, int argc, lo_message, void* user) {
  Received r;
  r.path = path;
  r.types = types;
  for (int i = 0; i < argc; ++i) {
    switch (types[i]) {
      case 'i': r.values.push_back(testing::OscArg<std::int32_t>(argv[i])); break;
      case 'f': r.values.push_back(testing::OscArg<float>(argv[i])); break;
      case 'd': r.values.push_back(testing::OscArg<double>(argv[i])); break;
      default: r.values.push_back(0); break;
    }
  }
  static_cast<std::vector<Received>*>(user)->push_back(r);
  return 0;
}

TEST(OscSkeletonSender, BundlesReachAnOscServerWithEveryJoint) {
  const SyntheticBody body = MakeSyntheticBody();
  const SkeletonStreamRig rig(body.model, 30);
  std::vector<Received> got;
  lo_server server = lo_server_new_with_proto(nullptr, LO_UDP, nullptr);  // a free port
  ASSERT_NE(server, nullptr);
  lo_server_add_method(server, nullptr, nullptr, Collect, &got);
  SenderOptions o;
  o.host = "127.0.0.1";
  o.port = lo_server_get_port(server);
  OscSkeletonSender sender(o, rig.description());

  std::mt19937 rng(3);
  std::vector<SkeletonFrame> sent;
  for (int i = 0; i < 3; ++i) {
    FrameFit fit;
    fit.status = i == 1 ? FitStatus::kPoor : FitStatus::kOk;
    fit.pose = RandomPose(body, RandomPoseOptions{}, rng);
    fit.world_from_joint = ForwardKinematics(body.model, fit.pose);
    sent.push_back(rig.Frame(10 + i, std::int64_t(i) * 33'333'333, fit));
  }
  FrameFit failed;
  failed.status = FitStatus::kFailed;
  sent.push_back(rig.Frame(13, 100'000'000, failed));
  for (const SkeletonFrame& f : sent) sender.Send(f);
  EXPECT_EQ(sender.stats().frames, 4u);
  EXPECT_EQ(sender.stats().failed, 0u);

  const std::size_t joints = rig.description().joints.size();
  EXPECT_EQ(sender.stats().datagrams, 3u * 2u + 1u);  // 21 joints do not fit one 1400-byte bundle
  EXPECT_LE(sender.stats().bytes, sender.stats().datagrams * kMaxDatagramBytes);
  const std::size_t expected = 3 * (2 + joints) + 1;
  for (int tries = 0; tries < 50 && got.size() < expected; ++tries) lo_server_recv_noblock(server, 100);
  lo_server_free(server);
  ASSERT_EQ(got.size(), expected);

  std::size_t at = 0;
  for (const SkeletonFrame& f : sent) {
    const Received& head = got[at++];
    EXPECT_EQ(head.path, "/hullcap/frame");
    EXPECT_EQ(head.types, "iid");
    EXPECT_EQ(head.values[0], f.frame);
    EXPECT_EQ(head.values[1], int(f.status));
    EXPECT_NEAR(head.values[2], double(f.timestamp_ns) * 1e-9, 1e-9);
    if (f.status == FrameStatus::kFailed) continue;
    for (std::size_t j = 0; j < joints; ++j) {
      if (got[at].path == "/hullcap/frame") {  // the second bundle of the frame: its frame message again
        EXPECT_EQ(got[at].values[0], f.frame);
        ++at;
      }
      const Received& m = got[at++];
      EXPECT_EQ(m.path, "/hullcap/joint/" + rig.description().joints[j].name);
      ASSERT_EQ(m.types, "fffffff");
      const JointPose& p = f.joints[j];
      for (int k = 0; k < 3; ++k) EXPECT_FLOAT_EQ(float(m.values[std::size_t(k)]), p.position[k]);
      EXPECT_FLOAT_EQ(float(m.values[3]), p.rotation.w());
      EXPECT_FLOAT_EQ(float(m.values[4]), p.rotation.x());
      EXPECT_FLOAT_EQ(float(m.values[5]), p.rotation.y());
      EXPECT_FLOAT_EQ(float(m.values[6]), p.rotation.z());
    }
  }
}

TEST(OscSkeletonSender, RefusesJointNamesOscReserves) {
  EXPECT_EQ(OscJointPath("LeftForeArm"), "/hullcap/joint/LeftForeArm");
  EXPECT_EQ(OscJointPath("mixamorig:Hips"), "/hullcap/joint/mixamorig:Hips");
  for (const char* bad : {"", "Left Arm", "a/b", "x*", "{hip}", "hip#"})
    EXPECT_THROW(OscJointPath(bad), InputError) << bad;
  SenderOptions o;
  o.port = 0;
  EXPECT_THROW(OscSkeletonSender(o, SkeletonDescription{}), InputError);
}

}  // namespace
}  // namespace hullcap::stream
