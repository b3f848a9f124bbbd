#include "icp/tracking_io.h"

#include "common/input_error.h"
#include "skeleton/forward_kinematics.h"
#include "tests/support/synthetic_body.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <random>

namespace hullcap {
namespace {

TrackedFrame SomeFrame(const SyntheticBody& body, std::uint32_t seed) {
  std::mt19937 rng(seed);
  TrackedFrame t;
  t.frame = 42;
  t.hull = "hulls/000042_surface.ply";
  t.fit.status = FitStatus::kPoor;
  t.fit.reason = "segment LeftHand matched the hull with only 40% of its points";
  t.fit.pose = RandomPose(body, RandomPoseOptions{}, rng);
  t.fit.world_from_joint = ForwardKinematics(body.model, t.fit.pose);
  t.fit.inlier_ratio = 0.812345;
  t.fit.data_explained = 0.9;
  t.fit.residual_rms = 0.0031;
  t.fit.segments.resize(body.model.JointCount());
  for (int i = 0; i < body.model.JointCount(); ++i) t.fit.segments[i].inlier_ratio = 0.5 + 0.01 * i;
  return t;
}

TEST(TrackingIo, PoseFileRoundTrip) {
  const SyntheticBody body = MakeSyntheticBody();
  const KinematicModel& m = body.model;
  const TrackedFrame t = SomeFrame(body, 3);
  const std::string text = TrackedFrameToJson(m, t);
  const TrackedFrame b = ParseTrackedFrame(m, text, "000042.json");
  EXPECT_EQ(b.frame, 42);
  EXPECT_EQ(b.hull, t.hull);
  EXPECT_EQ(b.fit.status, FitStatus::kPoor);
  EXPECT_EQ(b.fit.reason, t.fit.reason);
  EXPECT_NEAR(b.fit.inlier_ratio, t.fit.inlier_ratio, 1e-6);
  EXPECT_NEAR(b.fit.residual_rms, t.fit.residual_rms, 1e-7);
  EXPECT_LT((b.fit.pose.root_position - t.fit.pose.root_position).norm(), 1e-6);
  for (int i = 0; i < m.JointCount(); ++i) {
    EXPECT_LT((b.fit.pose.angles[i] - t.fit.pose.angles[i]).norm(), 1e-7) << m.name(i);
    EXPECT_LT((b.fit.world_from_joint[i].matrix() - t.fit.world_from_joint[i].matrix()).norm(), 1e-5) << m.name(i);
    EXPECT_NEAR(b.fit.segments[i].inlier_ratio, t.fit.segments[i].inlier_ratio, 1e-6);
  }
  // The quaternions in the file are the joints' motion rotations and world rotations.
  const nlohmann::json j = nlohmann::json::parse(text);
  for (int i = 0; i < m.JointCount(); ++i) {
    const auto& q = j["joints"][i]["quaternion"];
    const Eigen::Quaterniond file(q[0].get<double>(), q[1].get<double>(), q[2].get<double>(), q[3].get<double>());
    EXPECT_NEAR(std::abs(file.dot(MotionQuaternion(m, t.fit.pose, i))), 1.0, 1e-8) << m.name(i);
    const auto& w = j["joints"][i]["world_quaternion"];
    const Eigen::Quaterniond world(w[0].get<double>(), w[1].get<double>(), w[2].get<double>(), w[3].get<double>());
    EXPECT_NEAR(std::abs(world.dot(Eigen::Quaterniond(t.fit.world_from_joint[i].linear()))), 1.0, 1e-8);
    EXPECT_EQ(j["joints"][i]["angles_deg"].size(), std::size_t(m.DofCount(i)));
  }
}

TEST(TrackingIo, RejectsPoseFilesThatDoNotFitTheTemplate) {
  const SyntheticBody body = MakeSyntheticBody();
  const KinematicModel& m = body.model;
  const nlohmann::json good = nlohmann::json::parse(TrackedFrameToJson(m, SomeFrame(body, 4)));
  auto expect = [&](const nlohmann::json& j, const std::string& needle) {
    try {
      ParseTrackedFrame(m, j.dump(), "tracking/000042.json");
      FAIL() << needle;
    } catch (const InputError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find("tracking/000042.json"), std::string::npos) << msg;
      EXPECT_NE(msg.find(needle), std::string::npos) << msg;
    }
  };
  nlohmann::json j = good;
  j["status"] = "great";
  expect(j, "status");
  j = good;
  j["joints"][3]["name"] = "Tail";
  expect(j, "Neck");
  j = good;
  j["joints"][6]["axes"] = "XYZ";
  expect(j, "axes");
  j = good;
  j["joints"][6]["angles_deg"] = {1, 2, 3};
  expect(j, "angles_deg");
  j = good;
  j["joints"].erase(16);
  expect(j, "joints");
  j = good;
  j["format"] = "hullcap-pose/0";
  expect(j, "format");
  EXPECT_THROW(ParseTrackedFrame(m, "{\"format\":", "x.json"), InputError);
}

}  // namespace
}  // namespace hullcap
