#include "sim/joint_limits.h"
#include "sim/motion.h"
#include "sim_test_support.h"

#include "common/input_error.h"

#include <gtest/gtest.h>

#include <random>

namespace hullcap::sim {
namespace {

using testing::AveragePerformer;
constexpr double kDeg = 3.14159265358979323846 / 180.0;

std::vector<Motion> EveryMotion() {
  std::vector<Motion> m = AllPerformanceMotions();
  m.insert(m.begin(), Motion::kScanPose);
  m.push_back(Motion::kRangeOfMotion);
  return m;
}

TEST(JointLimits, SwingTwistRoundTrip) {
  std::mt19937 rng(3);
  for (int s = 0; s < kSimSegmentCount; ++s) {
    const SimSegment seg = SimSegment(s);
    const JointLimit& l = SegmentJointLimit(seg);
    for (int n = 0; n < 200; ++n) {
      std::uniform_real_distribution<double> a(l.swing_min[0], l.swing_max[0]), b(l.swing_min[1], l.swing_max[1]),
          t(l.twist_min, l.twist_max);
      double s0 = a(rng), s1 = b(rng);
      if (std::hypot(s0, s1) > 3.1) continue;  // beyond a half turn the swing wraps
      const double tw = std::clamp(t(rng), -3.1, 3.1);
      const Eigen::Quaterniond q = ComposeSwingTwist(seg, s0, s1, tw);
      const SwingTwist st = DecomposeSwingTwist(seg, q);
      EXPECT_NEAR(st.swing[0], s0, 1e-9) << SegmentName(seg);
      EXPECT_NEAR(st.swing[1], s1, 1e-9) << SegmentName(seg);
      EXPECT_NEAR(st.twist, tw, 1e-9) << SegmentName(seg);
      EXPECT_EQ(CheckJointLimit(seg, q), "");
    }
  }
  // Beyond the range: the elbow does not bend backwards.
  EXPECT_NE(CheckJointLimit(SimSegment::kLeftForeArm, ComposeSwingTwist(SimSegment::kLeftForeArm, 20 * kDeg, 0, 0)), "");
  EXPECT_NE(CheckJointLimit(SimSegment::kRightLeg, ComposeSwingTwist(SimSegment::kRightLeg, -30 * kDeg, 0, 0)), "");
}

TEST(Motion, JointLimitsHoldAlongEveryMotion) {
  const Performer& p = AveragePerformer();
  for (Motion m : EveryMotion())
    for (int f = 0; f < DefaultFrameCount(m); ++f) {
      const SimPose pose = MotionPose(m, p, f);
      for (int s = 0; s < kSimSegmentCount; ++s)
        ASSERT_EQ(CheckJointLimit(SimSegment(s), pose.local_rotation[s]), "") << MotionName(m) << " frame " << f;
    }
}

TEST(Motion, ScanPoseIsAnAPoseFacingMinusY) {
  const Performer& p = AveragePerformer();
  const PoseTruth t = p.Truth(MotionPose(Motion::kScanPose, p, 0));
  const Eigen::Vector3d down = (t.joint_position[int(SimSegment::kHips)] - t.joint_position[int(SimSegment::kNeck)]).normalized();
  for (SimSegment arm : {SimSegment::kLeftArm, SimSegment::kRightArm}) {
    const Eigen::Vector3d upper = (t.segment_end[int(arm)] - t.joint_position[int(arm)]).normalized();
    const double angle = std::acos(upper.dot(down)) / kDeg;
    EXPECT_GE(angle, 30.0) << SegmentName(arm);
    EXPECT_LE(angle, 45.0) << SegmentName(arm);
  }
  // Legs apart: ankles farther apart than the hip joints.
  const double hips = (t.joint_position[int(SimSegment::kLeftUpLeg)] - t.joint_position[int(SimSegment::kRightUpLeg)]).norm();
  const double ankles = (t.joint_position[int(SimSegment::kLeftFoot)] - t.joint_position[int(SimSegment::kRightFoot)]).norm();
  EXPECT_GT(ankles, hips + 0.1);
  // Facing -Y: toes point to -Y, the left side is +X, the nose (front of the head) is at -Y.
  for (SimSegment foot : {SimSegment::kLeftFoot, SimSegment::kRightFoot}) {
    const Eigen::Vector3d toe = t.segment_end[int(foot)] - t.joint_position[int(foot)];
    EXPECT_LT(toe.y(), -0.15);
    EXPECT_NEAR(toe.x(), 0.0, 0.01);
  }
  EXPECT_GT(t.joint_position[int(SimSegment::kLeftArm)].x(), 0.15);
  const TriangleMesh mesh = p.PosedMesh(MotionPose(Motion::kScanPose, p, 0));
  float front = 1e9f;
  for (int v = 0; v < p.VertexCount(); ++v)
    if (p.VertexSegment()[v] == int(SimSegment::kHead)) front = std::min(front, mesh.vertices[v].y());
  EXPECT_LT(front, t.head_centre.y() - 0.08);
}

TEST(Motion, PerformancesAreLongSmoothAndStayInTheVolume) {
  const Performer& p = AveragePerformer();
  for (Motion m : AllPerformanceMotions()) {
    const int n = DefaultFrameCount(m);
    EXPECT_GE(n, 100) << MotionName(m);
    PoseTruth prev = p.Truth(MotionPose(m, p, 0));
    double moved = 0;
    for (int f = 1; f < n; ++f) {
      const SimPose pose = MotionPose(m, p, f);
      const PoseTruth t = p.Truth(pose);
      for (int s = 0; s < kSimSegmentCount; ++s) {
        // No joint faster than 4 m/s: the motions are continuous.
        const double step = (t.joint_position[s] - prev.joint_position[s]).norm();
        EXPECT_LT(step, 4.0 / 30.0) << MotionName(m) << " frame " << f << " " << SegmentName(SimSegment(s));
        moved += step;
      }
      prev = t;
      if (f % 10 == 0) {
        // The whole skin inside the 2 x 2 m capture volume and above the floor.
        const TriangleMesh mesh = p.PosedMesh(pose);
        Eigen::Vector3f lo = Eigen::Vector3f::Constant(1e9f), hi = Eigen::Vector3f::Constant(-1e9f);
        for (const auto& v : mesh.vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
        EXPECT_GT(lo.x(), -1.0f) << MotionName(m) << " frame " << f;
        EXPECT_GT(lo.y(), -1.0f) << MotionName(m) << " frame " << f;
        EXPECT_LT(hi.x(), 1.0f) << MotionName(m) << " frame " << f;
        EXPECT_LT(hi.y(), 1.0f) << MotionName(m) << " frame " << f;
        EXPECT_LT(hi.z(), 2.2f) << MotionName(m) << " frame " << f;
        EXPECT_GT(lo.z(), -0.002f) << MotionName(m) << " frame " << f;
        EXPECT_LT(lo.z(), 0.002f) << MotionName(m) << " frame " << f;  // standing on the floor
      }
    }
    EXPECT_GT(moved, 1.0) << MotionName(m) << " hardly moves";
  }
}

// The range-of-motion trial moves every limb joint through a wide range: the spread of each limb
// segment's direction relative to its parent is large (what a functional joint-centre fit needs).
TEST(Motion, RangeOfMotionMovesEveryLimbJoint) {
  const Performer& p = AveragePerformer();
  const int n = DefaultFrameCount(Motion::kRangeOfMotion);
  for (SimSegment s : {SimSegment::kLeftArm, SimSegment::kRightArm, SimSegment::kLeftForeArm, SimSegment::kRightForeArm,
                       SimSegment::kLeftUpLeg, SimSegment::kRightUpLeg, SimSegment::kLeftLeg, SimSegment::kRightLeg}) {
    double widest = 0;
    const Eigen::Quaterniond first = MotionPose(Motion::kRangeOfMotion, p, 0).local_rotation[int(s)];
    for (int f = 0; f < n; f += 5)
      widest = std::max(widest, first.angularDistance(MotionPose(Motion::kRangeOfMotion, p, f).local_rotation[int(s)]));
    EXPECT_GT(widest, 40 * kDeg) << SegmentName(s);
  }
  EXPECT_EQ(ParseMotion("range_of_motion"), Motion::kRangeOfMotion);
}

TEST(Motion, WalkPathTravelsAndTurnTurns) {
  const Performer& p = AveragePerformer();
  const PoseTruth a = p.Truth(MotionPose(Motion::kWalkPath, p, 0));
  const PoseTruth b = p.Truth(MotionPose(Motion::kWalkPath, p, DefaultFrameCount(Motion::kWalkPath) - 1));
  EXPECT_GT((a.joint_position[0] - b.joint_position[0]).head<2>().norm(), 0.4);
  // Turn: the pelvis heading sweeps a full circle.
  double swept = 0;
  Eigen::Vector3d prev = Eigen::Vector3d::UnitY();
  for (int f = 0; f < DefaultFrameCount(Motion::kTurn); ++f) {
    const PoseTruth t = p.Truth(MotionPose(Motion::kTurn, p, f));
    const Eigen::Vector3d fwd = t.segment_rotation[0] * Eigen::Vector3d(0, -1, 0);
    if (f > 0) swept += std::atan2(prev.cross(fwd).z(), prev.dot(fwd));
    prev = fwd;
  }
  EXPECT_NEAR(swept / kDeg, 360.0, 5.0);
}

TEST(Motion, ArmAgainstTorsoTouchesTheTorso) {
  const Performer& p = AveragePerformer();
  const SimPose pose = MotionPose(Motion::kArmAgainstTorso, p, DefaultFrameCount(Motion::kArmAgainstTorso) - 1);
  const TriangleMesh mesh = p.PosedMesh(pose);
  // Some upper-arm skin lies inside the chest/abdomen skin: there is no gap between them.
  const auto& label = p.VertexSegment();
  const PoseTruth t = p.Truth(pose);
  int inside = 0;
  for (int v = 0; v < p.VertexCount(); v += 3)
    if (label[v] == int(SimSegment::kRightArm)) {
      const Eigen::Vector3d x = mesh.vertices[v].cast<double>();
      const Eigen::Vector3d c = t.joint_position[int(SimSegment::kChest)];
      // Horizontal distance to the chest axis smaller than the chest's half width.
      if ((x - c).head<2>().norm() < 0.15 && x.z() < t.joint_position[int(SimSegment::kNeck)].z()) ++inside;
    }
  EXPECT_GT(inside, 5);
}

// A limb pressed against the body lies against its skin, not inside it: no camera could see a
// forearm sunk into the belly (the hull would be the same as without it), so no tracker could.
TEST(Motion, ArmAgainstTorsoKeepsTheForearmsOutsideTheBody) {
  const Performer& p = AveragePerformer();
  // Both arms are against the body from 2.4 s on, while the chest twists.
  for (int frame : {75, 90, 105, DefaultFrameCount(Motion::kArmAgainstTorso) - 1}) {
    SCOPED_TRACE("frame " + std::to_string(frame));
    const SimPose pose = MotionPose(Motion::kArmAgainstTorso, p, frame);
    const TriangleMesh mesh = p.PosedMesh(pose);
    const PoseTruth t = p.Truth(pose);
    const auto& label = p.VertexSegment();
    for (SimSegment s : {SimSegment::kLeftForeArm, SimSegment::kRightForeArm}) {
      const Eigen::Vector3d a = t.joint_position[int(s)], b = t.joint_position[int(s) + 1];
      int vertices = 0, buried = 0, touching = 0;
      for (int v = 0; v < p.VertexCount(); v += 4) {
        if (label[v] != int(s)) continue;
        const Eigen::Vector3d x = mesh.vertices[v].cast<double>();
        const double u = std::clamp((x - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
        if (u < 0.15 || u > 0.85) continue;  // the elbow and wrist blend into their neighbours
        const Eigen::Vector3d out = (x - (a + u * (b - a))).normalized();
        ++vertices;
        // One centimetre out from the forearm's skin is still inside the body: that skin is buried.
        if (testing::WindingNumber(mesh, x + 0.01 * out) > 0.5) ++buried;
        // Pressed against the body: other skin within 3 cm of it, along its normal.
        else if (testing::WindingNumber(mesh, x + 0.03 * out) > 0.5) ++touching;
      }
      ASSERT_GT(vertices, 20) << SegmentName(s);
      EXPECT_LT(double(buried) / vertices, 0.3) << SegmentName(s) << ": " << buried << " of " << vertices
                                                 << " skin points buried in the body";
      EXPECT_GT(double(touching) / vertices, 0.05) << SegmentName(s) << ": " << touching << " of " << vertices
                                                   << " skin points within 3 cm of the body";
    }
  }
}

TEST(Motion, DeterministicAndNamed) {
  const Performer& p = AveragePerformer();
  for (Motion m : EveryMotion()) {
    EXPECT_EQ(ParseMotion(MotionName(m)), m);
    const SimPose a = MotionPose(m, p, 37), b = MotionPose(m, p, 37);
    EXPECT_EQ(a.root_position, b.root_position);
    for (int s = 0; s < kSimSegmentCount; ++s) EXPECT_EQ(a.local_rotation[s].coeffs(), b.local_rotation[s].coeffs());
  }
  EXPECT_THROW(ParseMotion("moonwalk"), InputError);
}

}  // namespace
}  // namespace hullcap::sim
