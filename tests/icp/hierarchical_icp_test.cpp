#include "icp/hierarchical_icp.h"

#include "common/input_error.h"

#include "skeleton/forward_kinematics.h"
#include "skeleton/joint_rotation.h"
#include "tests/support/synthetic_body.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

namespace hullcap {
namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

class HierarchicalIcpTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    body_ = new SyntheticBody(MakeSyntheticBody());
    model_ = new IcpModel(IcpModel::Prepare(MakeSyntheticTemplate(*body_)));
  }
  static void TearDownTestSuite() {
    delete model_;
    delete body_;
  }
  static SyntheticBody* body_;
  static IcpModel* model_;
};
SyntheticBody* HierarchicalIcpTest::body_ = nullptr;
IcpModel* HierarchicalIcpTest::model_ = nullptr;

// A random pose through forward kinematics, sampled afresh as a surface: every segment's direction
// comes back within 1 degree, every joint centre within 5 mm, every joint's whole motion rotation
// (which adds the twist of a segment about its own bone, the least visible part) within 3 degrees,
// and the frame is flagged ok.
TEST_F(HierarchicalIcpTest, RecoversRandomPosesWithinOneDegreePerJoint) {
  const KinematicModel& m = body_->model;
  std::mt19937 rng(1234);
  const FrameFitOptions options;
  for (int t = 0; t < 6; ++t) {
    const BodyPose truth = RandomPose(*body_, RandomPoseOptions{}, rng);
    const TemplateSurface data = SampleSyntheticSurface(*body_, truth, 0.01, 1000 + t);
    const FrameFit fit = FitFrame(*model_, data.positions, data.normals, options);
    EXPECT_EQ(fit.status, FitStatus::kOk) << fit.Summary();
    const auto wt = ForwardKinematics(m, truth);
    double worst_dir = 0, worst_rot = 0;
    for (int i = 0; i < m.JointCount(); ++i) {
      const double dir = std::acos(std::min(1.0, BoneDirectionWorld(fit.world_from_joint, i).dot(BoneDirectionWorld(wt, i)))) * kRadToDeg;
      const double rot = RotationAngleBetween(MotionRotation(m, fit.pose, i), MotionRotation(m, truth, i)) * kRadToDeg;
      EXPECT_LT(dir, 1.0) << "pose " << t << " joint " << m.name(i);
      EXPECT_LT(rot, 3.0) << "pose " << t << " joint " << m.name(i);
      EXPECT_LT((fit.world_from_joint[i].translation() - wt[i].translation()).norm(), 0.005) << m.name(i);
      worst_dir = std::max(worst_dir, dir);
      worst_rot = std::max(worst_rot, rot);
    }
    EXPECT_TRUE(WithinLimits(m, fit.pose, 1e-9));
    std::printf("pose %d: worst direction %.2f deg, worst joint rotation %.2f deg, %s\n", t, worst_dir, worst_rot,
                fit.Summary().c_str());
  }
}

// Starting from the previous frame's pose finds the same answer.
TEST_F(HierarchicalIcpTest, StartPoseGivesTheSameAnswer) {
  const KinematicModel& m = body_->model;
  std::mt19937 rng(1234);
  const BodyPose truth = RandomPose(*body_, RandomPoseOptions{}, rng);
  BodyPose previous = truth;  // a nearby pose: every joint off by a few degrees
  for (int i = 1; i < m.JointCount(); ++i)
    for (int k = 0; k < m.DofCount(i); ++k) previous.angles[i][k] += 0.05 * ((i + k) % 2 ? 1 : -1);
  ClampToLimits(m, &previous);
  const TemplateSurface data = SampleSyntheticSurface(*body_, truth, 0.01, 77);
  const FrameFit fit = FitFrame(*model_, data.positions, data.normals, FrameFitOptions{}, &previous);
  EXPECT_EQ(fit.status, FitStatus::kOk) << fit.Summary();
  EXPECT_TRUE(fit.from_start_pose);
  const auto wt = ForwardKinematics(m, truth);
  for (int i = 0; i < m.JointCount(); ++i) {
    EXPECT_LT(std::acos(std::min(1.0, BoneDirectionWorld(fit.world_from_joint, i).dot(BoneDirectionWorld(wt, i)))) * kRadToDeg, 1.0)
        << m.name(i);
    EXPECT_LT(RotationAngleBetween(MotionRotation(m, fit.pose, i), MotionRotation(m, truth, i)) * kRadToDeg, 3.0)
        << m.name(i);
  }
}

// Tracking: from a nearby previous pose the start pose's root alone is ranked and solved (one root
// candidate, one hierarchy) on most frames and gives the pose the full search gives; from a start turned round (a
// previous pose that is wrong) the fit is not confident, so every root start is ranked and the
// frame still comes out right, exactly as the full search would have it.
TEST_F(HierarchicalIcpTest, TrackingTriesTheStartPoseFirst) {
  const KinematicModel& m = body_->model;
  std::mt19937 rng(99);
  FrameFitOptions first;
  first.start_pose_first = true;
  const FrameFitOptions full;
  int quick_frames = 0;
  for (int t = 0; t < 4; ++t) {
    const BodyPose truth = RandomPose(*body_, RandomPoseOptions{}, rng);
    BodyPose previous = truth;
    for (int i = 1; i < m.JointCount(); ++i)
      for (int k = 0; k < m.DofCount(i); ++k) previous.angles[i][k] += 0.04 * ((i + k + t) % 2 ? 1 : -1);
    ClampToLimits(m, &previous);
    const TemplateSurface data = SampleSyntheticSurface(*body_, truth, 0.01, 300 + t);
    const FrameFit quick = FitFrame(*model_, data.positions, data.normals, first, &previous);
    const FrameFit all = FitFrame(*model_, data.positions, data.normals, full, &previous);
    EXPECT_EQ(quick.status, FitStatus::kOk) << quick.Summary();
    EXPECT_EQ(all.root_candidates, 1 + full.root_yaw_candidates);
    if (quick.root_candidates == 1) {
      ++quick_frames;
      EXPECT_EQ(quick.hypotheses, 1) << quick.Summary();
      EXPECT_TRUE(quick.from_start_pose);
    }
    // As near the truth as the full search, segment by segment, wherever the full search found the
    // segment (within 5 degrees; these random poses bend some hands where neither finds them).
    const auto wt = ForwardKinematics(m, truth);
    auto off = [&](const FrameFit& f, int i) {
      return std::acos(std::min(1.0, BoneDirectionWorld(f.world_from_joint, i).dot(BoneDirectionWorld(wt, i)))) * kRadToDeg;
    };
    for (int i = 0; i < m.JointCount(); ++i) {
      if (off(all, i) < 5.0) {
        EXPECT_LT(off(quick, i), off(all, i) + 0.5) << "pose " << t << " " << m.name(i);
      }
      EXPECT_LT((quick.world_from_joint[i].translation() - all.world_from_joint[i].translation()).norm(), 0.005)
          << "pose " << t << " " << m.name(i);
    }
  }
  EXPECT_GE(quick_frames, 3);

  // The body turned half round since the previous pose (the data turned about the vertical through
  // the root): the start's root alone cannot be confident, the full search takes over and finds
  // what a fit without a start finds.
  const BodyPose previous = RandomPose(*body_, RandomPoseOptions{}, rng);
  TemplateSurface data = SampleSyntheticSurface(*body_, previous, 0.01, 400);
  const Eigen::Vector3d up = model_->up();
  const Eigen::Vector3d pivot = previous.root_position;
  const Eigen::Matrix3d half = Eigen::AngleAxisd(3.14159265358979323846, up).toRotationMatrix();
  for (std::size_t k = 0; k < data.positions.size(); ++k) {
    data.positions[k] = (half * (data.positions[k].cast<double>() - pivot) + pivot).cast<float>();
    data.normals[k] = (half * data.normals[k].cast<double>()).cast<float>();
  }
  const FrameFit fit = FitFrame(*model_, data.positions, data.normals, first, &previous);
  const FrameFit fresh = FitFrame(*model_, data.positions, data.normals, FrameFitOptions{});
  const FrameFit searched = FitFrame(*model_, data.positions, data.normals, full, &previous);
  EXPECT_GT(fit.root_candidates, 1) << fit.Summary();
  EXPECT_EQ(fit.root_candidates, searched.root_candidates);
  for (int i = 0; i < m.JointCount(); ++i)  // what the full search gives, exactly
    EXPECT_TRUE(fit.world_from_joint[i].isApprox(searched.world_from_joint[i], 1e-12)) << m.name(i);
  EXPECT_EQ(fit.status, FitStatus::kOk) << fit.Summary();
  EXPECT_EQ(fresh.status, FitStatus::kOk) << fresh.Summary();
  for (int i = 0; i < m.JointCount(); ++i)
    EXPECT_LT((fit.world_from_joint[i].translation() - fresh.world_from_joint[i].translation()).norm(), 0.01)
        << m.name(i);
}

// A frame whose first root hypothesis fits well is not solved again from the turned-round one; solving
// every hypothesis (accept_segment_ratio = 1) gives the same pose.
TEST_F(HierarchicalIcpTest, AConfidentFirstHypothesisIsAccepted) {
  const KinematicModel& m = body_->model;
  std::mt19937 rng(1234);
  FrameFitOptions every;
  every.accept_segment_ratio = 1;
  int accepted = 0;
  for (int t = 0; t < 6; ++t) {
    const BodyPose truth = RandomPose(*body_, RandomPoseOptions{}, rng);
    const TemplateSurface data = SampleSyntheticSurface(*body_, truth, 0.01, 1000 + t);
    const FrameFit quick = FitFrame(*model_, data.positions, data.normals, FrameFitOptions{});
    const FrameFit all = FitFrame(*model_, data.positions, data.normals, every);
    EXPECT_EQ(all.hypotheses, every.root_hypotheses) << all.Summary();
    accepted += quick.hypotheses == 1;
    for (int i = 0; i < m.JointCount(); ++i)
      EXPECT_LT((quick.world_from_joint[i].translation() - all.world_from_joint[i].translation()).norm(), 1e-3)
          << "pose " << t << " " << m.name(i);
  }
  EXPECT_GE(accepted, 1);  // the synthetic poses turn every joint, hands too; most studio frames are accepted
}

// Bad frames are a status with a reason, not an exception.
TEST_F(HierarchicalIcpTest, FlagsFramesThatCannotBeFitted) {
  const FrameFit empty = FitFrame(*model_, {}, {}, FrameFitOptions{});
  EXPECT_EQ(empty.status, FitStatus::kFailed);
  EXPECT_NE(empty.reason.find("surface points"), std::string::npos);
  // Half of the body missing (everything above the pelvis cut away): flagged, not ok.
  const TemplateSurface full = SampleSyntheticSurface(*body_, NeutralPose(body_->model), 0.01, 5);
  std::vector<Eigen::Vector3f> p, n;
  for (int k = 0; k < full.size(); ++k)
    if (full.positions[k].z() < 0.9f) {
      p.push_back(full.positions[k]);
      n.push_back(full.normals[k]);
    }
  const FrameFit cut = FitFrame(*model_, p, n, FrameFitOptions{});
  EXPECT_NE(cut.status, FitStatus::kOk) << cut.Summary();
  EXPECT_FALSE(cut.reason.empty());
}

// A deep squat: the pelvis lowered 35 cm, pushed back and tipped forward 30 degrees, the thighs near
// horizontal and merged with the belly, the shins forward, the arms reaching forward. A pelvis fitted
// on its own slides along the thighs or turns round; started as the whole trunk it stays put. Every
// segment's direction within 3 degrees, every joint centre within 2 cm, flagged ok.
TEST_F(HierarchicalIcpTest, RecoversADeepSquat) {
  const KinematicModel& m = body_->model;
  constexpr double kDeg = 3.14159265358979323846 / 180;
  BodyPose squat = NeutralPose(m);
  const Eigen::Vector3d forward = ForwardKinematics(m, squat)[0].linear().col(0);
  squat.root_position += Eigen::Vector3d(0, 0, -0.35) - 0.1 * forward;
  squat.angles[m.Find("Hips")][1] = 30 * kDeg;   // ZYX: the Y angle tips the pelvis forward
  squat.angles[m.Find("Spine")][1] = 18 * kDeg;
  squat.angles[m.Find("Chest")][1] = 10 * kDeg;
  squat.angles[m.Find("Neck")][1] = -25 * kDeg;
  for (const char* side : {"Left", "Right"}) {
    const std::string s = side;
    squat.angles[m.Find(s + "UpLeg")][0] = 105 * kDeg;  // YXZ: flexion first
    squat.angles[m.Find(s + "Leg")][0] = -107 * kDeg;
    squat.angles[m.Find(s + "Arm")][1] = 55 * kDeg;
    squat.angles[m.Find(s + "ForeArm")][0] = 12 * kDeg;
  }
  ASSERT_TRUE(WithinLimits(m, squat, 1e-9));
  const TemplateSurface data = SampleSyntheticSurface(*body_, squat, 0.01, 4242);
  const auto wt = ForwardKinematics(m, squat);
  const FrameFit fit = FitFrame(*model_, data.positions, data.normals, FrameFitOptions{});
  EXPECT_EQ(fit.status, FitStatus::kOk) << fit.Summary();
  double worst_dir = 0, worst_cm = 0;
  for (int i = 0; i < m.JointCount(); ++i) {
    const double dir = std::acos(std::min(1.0, BoneDirectionWorld(fit.world_from_joint, i).dot(BoneDirectionWorld(wt, i)))) * kRadToDeg;
    const double cm = 100 * (fit.world_from_joint[i].translation() - wt[i].translation()).norm();
    EXPECT_LT(dir, 3.0) << m.name(i);
    EXPECT_LT(cm, 2.0) << m.name(i);
    worst_dir = std::max(worst_dir, dir);
    worst_cm = std::max(worst_cm, cm);
  }
  std::printf("squat: worst direction %.2f deg, worst joint centre %.2f cm, %s\n", worst_dir, worst_cm,
              fit.Summary().c_str());
  FrameFitOptions pelvis_alone;
  pelvis_alone.root_trunk_segments = 0;
  const FrameFit alone = FitFrame(*model_, data.positions, data.normals, pelvis_alone);
  std::printf("squat, root ranked on the pelvis alone: root %.1f cm off, %s\n",
              100 * (alone.world_from_joint[0].translation() - wt[0].translation()).norm(), alone.Summary().c_str());
}

TEST_F(HierarchicalIcpTest, OptionsNameTheWrongField) {
  FrameFitOptions o;
  EXPECT_EQ(o.Check(), "");
  o.segment.trim_fraction = 0;
  EXPECT_NE(o.Check().find("trim_fraction"), std::string::npos);
  o = FrameFitOptions{};
  o.failed_inlier_ratio = 0.9;
  EXPECT_NE(o.Check().find("failed_inlier_ratio"), std::string::npos);
  o = FrameFitOptions{};
  o.root_trunk_segments = -1;
  EXPECT_NE(o.Check().find("root_trunk_segments"), std::string::npos);
  o = FrameFitOptions{};
  o.refine.label_every = 0;
  EXPECT_NE(o.Check().find("label_every"), std::string::npos);
  o = FrameFitOptions{};
  o.accept_segment_ratio = 1.5;
  EXPECT_NE(o.Check().find("accept_segment_ratio"), std::string::npos);
  EXPECT_THROW(FitFrame(*model_, {}, {}, o), InputError);
  IcpModelOptions mo;
  mo.pairing_spacing = -0.01;
  EXPECT_NE(mo.Check().find("pairing_spacing"), std::string::npos);
}

// The refinement's economies (labels renewed every other iteration, data paired with a sparser
// subset of the template) land where labelling every iteration against every template point does.
TEST_F(HierarchicalIcpTest, RefinementEconomiesKeepThePose) {
  const KinematicModel& m = body_->model;
  IcpModelOptions dense;
  dense.pairing_spacing = 0;
  const IcpModel every_point = IcpModel::Prepare(MakeSyntheticTemplate(*body_), dense);
  FrameFitOptions every_iteration;
  every_iteration.refine.label_every = 1;
  std::mt19937 rng(99);
  for (int t = 0; t < 3; ++t) {
    const BodyPose truth = RandomPose(*body_, RandomPoseOptions{}, rng);
    const TemplateSurface data = SampleSyntheticSurface(*body_, truth, 0.01, 2000 + t);
    const FrameFit quick = FitFrame(*model_, data.positions, data.normals, FrameFitOptions{});
    const FrameFit full = FitFrame(every_point, data.positions, data.normals, every_iteration);
    ASSERT_EQ(quick.status, FitStatus::kOk) << quick.Summary();
    ASSERT_EQ(full.status, FitStatus::kOk) << full.Summary();
    for (int i = 0; i < m.JointCount(); ++i) {
      const double dir =
          std::acos(std::min(1.0, BoneDirectionWorld(quick.world_from_joint, i).dot(BoneDirectionWorld(full.world_from_joint, i)))) *
          kRadToDeg;
      EXPECT_LT(dir, 0.5) << "pose " << t << " " << m.name(i);
      EXPECT_LT((quick.world_from_joint[i].translation() - full.world_from_joint[i].translation()).norm(), 0.003)
          << "pose " << t << " " << m.name(i);
    }
  }
}

// A template scanned with the elbows bent (as people hold a scan pose): its neutral forearm is
// flexed, so a hinge limit counted from the neutral pose would keep a straight arm out of reach.
// The model is the synthetic body's own, placed as it stands in the scan pose (every fixed frame
// the scan's moving frame: the elbow's axis across the bend, the forearm's Z along the bent bone).
BodyTemplate BentElbowTemplate(const SyntheticBody& body, double elbow_deg) {
  const KinematicModel& m = body.model;
  BodyPose scan = NeutralPose(m);
  for (const char* name : {"LeftForeArm", "RightForeArm"}) scan.angles[m.Find(name)][0] = elbow_deg / kRadToDeg;
  const std::vector<Eigen::Isometry3d> w = ForwardKinematics(m, scan);
  std::vector<JointDefinition> joints(m.JointCount());
  for (int j = 0; j < m.JointCount(); ++j) {
    joints[j] = m.joint(j);
    joints[j].origin = w[j].translation();
    joints[j].world_from_fixed = w[j].linear();
  }
  BodyTemplate t;
  t.model = KinematicModel::Build(joints, "bent-elbow template");
  t.forward = body.landmarks.forward;
  t.up = body.landmarks.up;
  t.surface = SampleSyntheticSurface(body, scan, 0.01, 77);
  t.provenance.builder = "test: synthetic body scanned with bent elbows";
  return t;
}

// The tracker measures the bend and counts the limits from the straight arm: nearly straight arms
// (a walk's) come back within 2 degrees; with the limits as given they are held tens of degrees off.
TEST_F(HierarchicalIcpTest, HingeLimitsCountFromTheStraightLimb) {
  const KinematicModel& m = body_->model;
  const BodyTemplate bent = BentElbowTemplate(*body_, 70);
  const IcpModel model = IcpModel::Prepare(bent);
  for (const char* name : {"LeftForeArm", "RightForeArm"}) {
    const int j = model.kinematics().Find(name);
    EXPECT_NEAR(StraightHingeAngle(bent.model, j) * kRadToDeg, -70, 0.5) << name;
    EXPECT_NEAR(model.kinematics().joint(j).limits[0].min, bent.model.joint(j).limits[0].min - 70 / kRadToDeg, 0.01);
  }
  // The straight synthetic body: nothing moves.
  for (int j = 0; j < m.JointCount(); ++j) EXPECT_NEAR(StraightHingeAngle(m, j), 0.0, 1e-6) << m.name(j);

  IcpModelOptions as_given;
  as_given.hinge_limits_from_straight = false;
  const IcpModel unshifted = IcpModel::Prepare(bent, as_given);
  std::mt19937 rng(4321);
  RandomPoseOptions walk;
  walk.min_hinge_deg = 3;
  walk.max_hinge_deg = 15;
  walk.max_joint_deg = 15;
  for (int t = 0; t < 3; ++t) {
    const BodyPose truth = RandomPose(*body_, walk, rng);
    const TemplateSurface data = SampleSyntheticSurface(*body_, truth, 0.01, 3000 + t);
    const auto wt = ForwardKinematics(m, truth);
    const FrameFit fit = FitFrame(model, data.positions, data.normals, FrameFitOptions{});
    const FrameFit stuck = FitFrame(unshifted, data.positions, data.normals, FrameFitOptions{});
    EXPECT_EQ(fit.status, FitStatus::kOk) << fit.Summary();
    for (const char* name : {"LeftForeArm", "RightForeArm", "LeftArm", "RightArm"}) {
      const int j = m.Find(name);
      const double dir = std::acos(std::min(1.0, BoneDirectionWorld(fit.world_from_joint, j).dot(BoneDirectionWorld(wt, j))));
      EXPECT_LT(dir * kRadToDeg, 2.0) << "pose " << t << " " << name;
    }
    // Counted from the bent scan, the limit holds the forearm tens of degrees short of straight.
    const int fore = m.Find("LeftForeArm");
    const double off = std::acos(std::min(1.0, BoneDirectionWorld(stuck.world_from_joint, fore).dot(BoneDirectionWorld(wt, fore))));
    EXPECT_GT(off * kRadToDeg, 20.0) << "pose " << t;
  }
}

// A limb the hierarchy misses (here made certain by fitting each segment from its neutral rotation
// alone: an arm raised forwards and a forearm folded are out of reach of a rotation-only ICP from
// the hanging arm) is mended by the recovery aimed at that chain: its first joint refitted from the
// coarse grid while the rest of the body stays, with no further root hypothesis solved. The search
// over every root orientation instead (limb_recovery_starts = 0) solves more hierarchies.
TEST_F(HierarchicalIcpTest, RecoveryRefitsThePoorLimbNotTheRoot) {
  const KinematicModel& m = body_->model;
  constexpr double kDeg = 3.14159265358979323846 / 180;
  BodyPose reach = NeutralPose(m);
  reach.angles[m.Find("LeftArm")][1] = 165 * kDeg;
  reach.angles[m.Find("LeftForeArm")][0] = 40 * kDeg;
  ASSERT_TRUE(WithinLimits(m, reach, 1e-9));
  const TemplateSurface data = SampleSyntheticSurface(*body_, reach, 0.01, 99);
  const auto wt = ForwardKinematics(m, reach);
  FrameFitOptions neutral_only;
  neutral_only.coarse_starts = 0;
  neutral_only.segment_retry_ratio = 0;
  FrameFitOptions no_recovery = neutral_only;
  no_recovery.recover = false;
  FrameFitOptions root_search = neutral_only;
  root_search.limb_recovery_starts = 0;
  const FrameFit stuck = FitFrame(*model_, data.positions, data.normals, no_recovery);
  const FrameFit limb = FitFrame(*model_, data.positions, data.normals, neutral_only);
  const FrameFit root = FitFrame(*model_, data.positions, data.normals, root_search);
  auto off_deg = [&](const FrameFit& f, const char* name) {
    const int j = m.Find(name);
    return std::acos(std::min(1.0, BoneDirectionWorld(f.world_from_joint, j).dot(BoneDirectionWorld(wt, j)))) * kRadToDeg;
  };
  EXPECT_NE(stuck.status, FitStatus::kOk) << stuck.Summary();
  EXPECT_GT(off_deg(stuck, "LeftArm"), 30.0);
  EXPECT_EQ(limb.status, FitStatus::kOk) << limb.Summary();
  EXPECT_TRUE(limb.recovered);
  EXPECT_EQ(limb.hypotheses, stuck.hypotheses);
  EXPECT_GT(root.hypotheses, stuck.hypotheses);
  // The root search solves at most recovery.other_solved of the other hypotheses (and then the wide
  // starts' best wide_solved): none of either, and no hierarchy is added to the stuck fit's.
  FrameFitOptions capped = root_search;
  capped.recovery.other_solved = 0;
  capped.recovery.wide_solved = 0;
  EXPECT_EQ(FitFrame(*model_, data.positions, data.normals, capped).hypotheses, stuck.hypotheses);
  capped.recovery.other_solved = 1;
  EXPECT_LE(FitFrame(*model_, data.positions, data.normals, capped).hypotheses, stuck.hypotheses + 1);
  for (const char* name : {"LeftArm", "LeftForeArm", "LeftHand", "RightArm", "Chest"})
    EXPECT_LT(off_deg(limb, name), 3.0) << name;
  std::printf("raised arm: no recovery %.1f deg (%s); limb recovery %.2f deg (%s); root search %.1f deg (%s)\n",
              off_deg(stuck, "LeftArm"), stuck.Summary().c_str(), off_deg(limb, "LeftArm"), limb.Summary().c_str(),
              off_deg(root, "LeftArm"), root.Summary().c_str());
}

// A workspace reused from frame to frame (as TrackSession's threads do) gives every frame exactly
// the answer a fresh one does, with the model's prepared coarse grid and with one computed per frame.
TEST_F(HierarchicalIcpTest, ReusedWorkspaceGivesTheSameAnswer) {
  std::mt19937 rng(4321);
  std::vector<TemplateSurface> frames;
  for (int t = 0; t < 3; ++t)
    frames.push_back(SampleSyntheticSurface(*body_, RandomPose(*body_, RandomPoseOptions{}, rng), 0.01, 500 + t));
  FrameFitOptions own_grid;  // a grid the model has not prepared, and every segment tries it
  own_grid.coarse_directions = 40;
  own_grid.coarse_accept_ratio = 1;
  for (const FrameFitOptions& o : {FrameFitOptions{}, own_grid}) {
    FitWorkspace reused;
    for (const TemplateSurface& f : frames) {
      const FrameFit a = FitFrame(*model_, f.positions, f.normals, o, nullptr, &reused);
      const FrameFit b = FitFrame(*model_, f.positions, f.normals, o);
      EXPECT_EQ(a.status, b.status);
      EXPECT_EQ(a.inlier_ratio, b.inlier_ratio);
      EXPECT_EQ(a.data_explained, b.data_explained);
      EXPECT_EQ(a.hypotheses, b.hypotheses);
      EXPECT_TRUE(a.pose.root_position == b.pose.root_position);
      ASSERT_EQ(a.world_from_joint.size(), b.world_from_joint.size());
      for (std::size_t j = 0; j < a.world_from_joint.size(); ++j)
        EXPECT_TRUE(a.world_from_joint[j].matrix() == b.world_from_joint[j].matrix()) << j;
    }
  }
}

}  // namespace
}  // namespace hullcap
