// The stream's byte layout (docs/streaming.md): description and frame round trips, the sizes the
// document states, and every truncated, padded or damaged datagram refused with a sentence.
#include "studio_app/stream/skeleton_stream_format.h"

#include "common/input_error.h"

#include <gtest/gtest.h>

#include <cstring>
#include <random>

namespace hullcap::stream {
namespace {

SkeletonDescription Description(int joints, const std::string& prefix = "Joint") {
  SkeletonDescription d;
  d.skeleton_id = 0xC0FFEE;
  d.fps = 30;
  for (int j = 0; j < joints; ++j) {
    StreamJoint J;
    J.name = prefix + std::to_string(j);
    J.parent = j - 1;
    J.rest_offset = Eigen::Vector3f(0.01f * j, -0.02f * j, 0.1f);
    J.rest_rotation = Eigen::Quaternionf(Eigen::AngleAxisf(0.1f * j, Eigen::Vector3f(1, 2, 3).normalized()));
    J.bone_length = 0.1f + 0.01f * j;
    d.joints.push_back(J);
  }
  return d;
}

SkeletonFrame Frame(int joints) {
  SkeletonFrame f;
  f.skeleton_id = 0xC0FFEE;
  f.frame = 1234;
  f.timestamp_ns = 41'133'333'333;
  f.status = FrameStatus::kPoor;
  std::mt19937 rng(3);
  std::normal_distribution<float> n(0.f, 1.f);
  for (int j = 0; j < joints; ++j) {
    JointPose p;
    p.position = Eigen::Vector3f(n(rng), n(rng), n(rng));
    p.rotation = Eigen::Quaternionf(n(rng), n(rng), n(rng), n(rng)).normalized();
    f.joints.push_back(p);
  }
  return f;
}

std::string DecodeError(const std::vector<std::uint8_t>& bytes, bool frame) {
  try {
    if (frame) DecodeSkeletonFrame(bytes.data(), bytes.size());
    else DecodeSkeletonDescription(bytes.data(), bytes.size());
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(SkeletonStreamFormat, FrameRoundTripIsExact) {
  const SkeletonFrame f = Frame(21);
  const std::vector<std::uint8_t> bytes = EncodeSkeletonFrame(f, 77);
  EXPECT_EQ(bytes.size(), SkeletonFrameBytes(21));
  EXPECT_EQ(bytes.size(), 624u);  // the figure docs/streaming.md gives for 21 joints
  EXPECT_EQ(std::memcmp(bytes.data(), "HCSK", 4), 0);
  const MessageHeader h = DecodeMessageHeader(bytes.data(), bytes.size());
  EXPECT_EQ(h.type, MessageType::kFrame);
  EXPECT_EQ(h.sequence, 77u);
  EXPECT_EQ(h.joint_count, 21);
  const SkeletonFrame g = DecodeSkeletonFrame(bytes.data(), bytes.size());
  EXPECT_EQ(g.skeleton_id, f.skeleton_id);
  EXPECT_EQ(g.frame, f.frame);
  EXPECT_EQ(g.timestamp_ns, f.timestamp_ns);
  EXPECT_EQ(g.status, FrameStatus::kPoor);
  ASSERT_EQ(g.joints.size(), f.joints.size());
  for (std::size_t j = 0; j < f.joints.size(); ++j) {
    EXPECT_EQ(g.joints[j].position, f.joints[j].position) << j;
    EXPECT_EQ(g.joints[j].rotation.coeffs(), f.joints[j].rotation.coeffs()) << j;
  }
}

TEST(SkeletonStreamFormat, LayoutIsLittleEndianAsDocumented) {
  SkeletonFrame f = Frame(1);
  f.frame = 0x01020304;
  f.timestamp_ns = 0x0102030405060708;
  f.joints[0].position = Eigen::Vector3f(1.0f, 0, 0);
  const std::vector<std::uint8_t> b = EncodeSkeletonFrame(f, 0x0A0B0C0D);
  EXPECT_EQ(b[4], 1);   // version 1
  EXPECT_EQ(b[5], 0);
  EXPECT_EQ(b[6], 2);   // type frame
  EXPECT_EQ(b[8], 0x0D);  // sequence, low byte first
  EXPECT_EQ(b[11], 0x0A);
  EXPECT_EQ(b[16], 1);  // joint count
  EXPECT_EQ(b[20], 0x04);  // frame
  EXPECT_EQ(b[24], 0x08);  // timestamp
  EXPECT_EQ(b[31], 0x01);
  EXPECT_EQ(b[32], 1);  // status poor
  float x;
  std::memcpy(&x, &b[36], 4);
  EXPECT_EQ(x, 1.0f);
}

TEST(SkeletonStreamFormat, DescriptionRoundTripAndSize) {
  const SkeletonDescription d = Description(21);
  const std::vector<std::uint8_t> bytes = EncodeSkeletonDescription(d, 5);
  const SkeletonDescription e = DecodeSkeletonDescription(bytes.data(), bytes.size());
  EXPECT_EQ(e.skeleton_id, d.skeleton_id);
  EXPECT_EQ(e.fps, 30.f);
  ASSERT_EQ(e.joints.size(), 21u);
  for (std::size_t j = 0; j < 21; ++j) {
    EXPECT_EQ(e.joints[j].name, d.joints[j].name);
    EXPECT_EQ(e.joints[j].parent, d.joints[j].parent);
    EXPECT_EQ(e.joints[j].rest_offset, d.joints[j].rest_offset);
    EXPECT_EQ(e.joints[j].rest_rotation.coeffs(), d.joints[j].rest_rotation.coeffs());
    EXPECT_EQ(e.joints[j].bone_length, d.joints[j].bone_length);
  }
  // 24 bytes before the joints, 35 per joint plus its name.
  std::size_t names = 0;
  for (const StreamJoint& j : d.joints) names += j.name.size();
  EXPECT_EQ(bytes.size(), 24 + 35 * 21 + names);
}

TEST(SkeletonStreamFormat, FailedFrameCarriesNoJoints) {
  SkeletonFrame f = Frame(0);
  f.status = FrameStatus::kFailed;
  const std::vector<std::uint8_t> bytes = EncodeSkeletonFrame(f, 1);
  EXPECT_EQ(bytes.size(), kFrameHeaderBytes);
  EXPECT_EQ(DecodeSkeletonFrame(bytes.data(), bytes.size()).status, FrameStatus::kFailed);
  f.joints = Frame(3).joints;
  EXPECT_THROW(EncodeSkeletonFrame(f, 1), InputError);
  f.status = FrameStatus::kOk;
  f.joints.clear();
  EXPECT_THROW(EncodeSkeletonFrame(f, 1), InputError);
}

TEST(SkeletonStreamFormat, EveryTruncationAndPaddingIsRefused) {
  for (const bool frame : {true, false}) {
    const std::vector<std::uint8_t> full = frame ? EncodeSkeletonFrame(Frame(5), 1) : EncodeSkeletonDescription(Description(5), 1);
    ASSERT_EQ(DecodeError(full, frame), "");
    for (std::size_t n = 0; n < full.size(); ++n) {
      const std::vector<std::uint8_t> cut(full.begin(), full.begin() + std::ptrdiff_t(n));
      const std::string e = DecodeError(cut, frame);
      EXPECT_NE(e, "") << "a datagram cut to " << n << " bytes was accepted";
      EXPECT_NE(e.find("skeleton stream"), std::string::npos) << e;
    }
    std::vector<std::uint8_t> padded = full;
    padded.push_back(0);
    EXPECT_NE(DecodeError(padded, frame).find("after its last joint"), std::string::npos) << DecodeError(padded, frame);
  }
}

TEST(SkeletonStreamFormat, DamagedDatagramsAreRefusedWithASentence) {
  const std::vector<std::uint8_t> good = EncodeSkeletonFrame(Frame(3), 1);
  auto with = [&](std::size_t at, std::uint8_t v) {
    std::vector<std::uint8_t> b = good;
    b[at] = v;
    return DecodeError(b, true);
  };
  EXPECT_NE(with(0, 'X').find("magic"), std::string::npos);
  EXPECT_NE(with(4, 2).find("version 2"), std::string::npos);
  EXPECT_NE(with(6, 9).find("type 9"), std::string::npos);
  EXPECT_NE(with(32, 7).find("unknown status 7"), std::string::npos);
  EXPECT_NE(with(16, 4).find("truncated"), std::string::npos);  // claims 4 joints, holds 3
  EXPECT_NE(with(32, 2).find("failed"), std::string::npos);    // failed with joints
  // A rotation scaled away from unit length; a NaN position.
  std::vector<std::uint8_t> b = good;
  const float two = 2.0f, nan = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(&b[36 + 12], &two, 4);
  EXPECT_NE(DecodeError(b, true).find("unit quaternion"), std::string::npos) << DecodeError(b, true);
  b = good;
  std::memcpy(&b[36], &nan, 4);
  EXPECT_NE(DecodeError(b, true).find("non-finite"), std::string::npos) << DecodeError(b, true);
  // A frame is not a description and the other way round.
  EXPECT_NE(DecodeError(good, false).find("not a skeleton description"), std::string::npos);
  const std::vector<std::uint8_t> d = EncodeSkeletonDescription(Description(3), 1);
  EXPECT_NE(DecodeError(d, true).find("not a frame"), std::string::npos);
  // A description whose second joint names a later parent.
  std::vector<std::uint8_t> p = d;
  const std::size_t second = 24 + 35 + Description(3).joints[0].name.size();
  p[second] = 2;
  EXPECT_NE(DecodeError(p, false).find("parent"), std::string::npos) << DecodeError(p, false);
  // Random bytes after a valid header never escape as anything but InputError.
  std::mt19937 rng(9);
  for (int i = 0; i < 2000; ++i) {
    std::vector<std::uint8_t> r = i % 2 ? good : d;
    for (int k = 0; k < 4; ++k) r[rng() % r.size()] = std::uint8_t(rng());
    if (i % 3 == 0) r.resize(rng() % (r.size() + 1));
    try {
      DecodeSkeletonFrame(r.data(), r.size());
    } catch (const InputError&) {
    }
    try {
      DecodeSkeletonDescription(r.data(), r.size());
    } catch (const InputError&) {
    }
  }
}

TEST(SkeletonStreamFormat, EncoderRefusesWhatNoClientCouldRead) {
  SkeletonDescription d = Description(3);
  d.joints[2].parent = 2;
  EXPECT_THROW(EncodeSkeletonDescription(d, 0), InputError);
  d = Description(3);
  d.joints[1].name = "";
  EXPECT_THROW(EncodeSkeletonDescription(d, 0), InputError);
  d = Description(3);
  d.joints[1].bone_length = 0;
  EXPECT_THROW(EncodeSkeletonDescription(d, 0), InputError);
  // Too long for one datagram: 40 joints of long names.
  try {
    EncodeSkeletonDescription(Description(40, "mixamorig:VeryLongJointName"), 0);
    ADD_FAILURE() << "an oversized description was encoded";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("1400"), std::string::npos) << e.what();
  }
  SkeletonFrame f = Frame(2);
  f.joints[1].rotation.coeffs() *= 3.f;
  EXPECT_THROW(EncodeSkeletonFrame(f, 0), InputError);
}

}  // namespace
}  // namespace hullcap::stream
