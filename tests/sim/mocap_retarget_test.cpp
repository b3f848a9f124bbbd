#include "sim/mocap_retarget.h"
#include "sim_test_support.h"

#include "common/input_error.h"
#include "sim/joint_limits.h"
#include "sim/simulate.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

namespace hullcap::sim {
namespace {

namespace fs = std::filesystem;
using testing::AveragePerformer;
using S = SimSegment;
constexpr double kDeg = 3.14159265358979323846 / 180.0;

std::string Excerpt(const std::string& name) { return std::string(HULLCAP_MOCAP_TEST_DATA) + "/" + name; }
const char* kCmu = "cmu_01_01_jump_excerpt.bvh";
const char* kCc = "cmu_02_01_walk_cc_excerpt.bvh";
const char* kDaz = "cmu_60_10_salsa_daz_excerpt.bvh";

double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) / kDeg;
}

// Limb bones whose source joint and the joint mapped to its child are parent and child in every map.
const S kDirectBones[] = {S::kLeftArm,   S::kLeftForeArm, S::kRightArm,   S::kRightForeArm,
                          S::kLeftUpLeg, S::kLeftLeg,     S::kRightUpLeg, S::kRightLeg};
S Child(S s) { return S(int(s) + 1); }

std::string MappedJoint(const MocapMap& m, S s) {
  for (const auto& [joint, seg] : m.joints)
    if (seg == s) return joint;
  return "";
}

TEST(MocapMap, BuiltInMapsParseAndMapEveryRequiredSegment) {
  for (const std::string& n : BuiltInMocapMapNames()) {
    const MocapMap& m = BuiltInMocapMap(n);
    EXPECT_EQ(m.name, n);
    EXPECT_FALSE(m.description.empty());
    for (S s : RequiredMocapSegments()) EXPECT_NE(MappedJoint(m, s), "") << n << " " << SegmentName(s);
  }
  EXPECT_THROW(BuiltInMocapMap("mixamo"), InputError);
}

TEST(MocapMap, ChoosesTheMapByTheFilesJointNames) {
  EXPECT_EQ(ChooseMocapMap(LoadBvh(Excerpt(kCmu))).name, "cmu");
  EXPECT_EQ(ChooseMocapMap(LoadBvh(Excerpt(kCc))).name, "cc");
  EXPECT_EQ(ChooseMocapMap(LoadBvh(Excerpt(kDaz))).name, "daz");
  EXPECT_EQ(ResolveMocapMap(LoadBvh(Excerpt(kCmu)), "auto").name, "cmu");
  EXPECT_EQ(ResolveMocapMap(LoadBvh(Excerpt(kCmu)), "daz").name, "daz");
  // A skeleton with none of the names: the error lists every map's share.
  const BvhClip odd = ParseBvh(
      "HIERARCHY\nROOT pelvis\n{\nOFFSET 0 0 0\nCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation "
      "Yrotation\n"
      "End Site\n{\nOFFSET 0 1 0\n}\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n0 0 0 0 0 0\n",
      "odd.bvh");
  try {
    ChooseMocapMap(odd);
    ADD_FAILURE() << "no map should fit";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("odd.bvh"), std::string::npos) << m;
    EXPECT_NE(m.find("cmu: 0 of 17 names"), std::string::npos) << m;
  }
  // The wrong map named explicitly: the missing joints are named.
  try {
    RetargetBvh(LoadBvh(Excerpt(kCmu)), BuiltInMocapMap("daz"));
    ADD_FAILURE() << "the daz map does not fit a CMU clip";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'hip'"), std::string::npos) << e.what();
  }
}

TEST(MocapMap, MapFileErrorsNameTheField) {
  auto error = [](const std::string& text) -> std::string {
    try {
      ParseMocapMap(text, "my_map.json");
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  };
  std::string full = "{\"format\": \"hullcap-mocap-map/1\", \"name\": \"mine\", \"joints\": {";
  for (S s : RequiredMocapSegments())
    full += std::string(s == S::kHips ? "" : ", ") + "\"j" + SegmentName(s) + "\": \"" + SegmentName(s) + "\"";
  EXPECT_EQ(error(full + "}}"), "");
  EXPECT_EQ(ParseMocapMap(full + "}}", "my_map.json").joints.size(), RequiredMocapSegments().size());
  EXPECT_NE(error(full + ", \"x\": \"Elbow\"}}").find("'Elbow' is not a simulator segment"), std::string::npos);
  EXPECT_NE(error(full + ", \"x\": \"Hips\"}}").find("Hips is mapped twice"), std::string::npos);
  EXPECT_NE(error(full + "}, \"up\": \"Y\"}").find("up must be"), std::string::npos);
  EXPECT_NE(error("{\"name\": \"x\"}").find("\"format\" is missing"), std::string::npos);
  EXPECT_NE(error("{\"format\": \"hullcap-mocap-map/1\", \"name\": \"x\", \"joints\": {\"a\": \"Hips\"}}")
                .find("maps no joint to LeftUpLeg"),
            std::string::npos);
  EXPECT_NE(error("{").find("'my_map.json': not valid JSON"), std::string::npos);
}

// The CMU skeleton's zero pose (a T-pose) as a one-frame clip.
BvhClip ZeroPoseClip(const BvhClip& clip) {
  BvhClip z = clip;
  z.frame_count = 1;
  z.values.assign(clip.channel_count, 0.0);
  return z;
}

TEST(MocapRetarget, ZeroPoseGivesTheSourceBoneDirections) {
  const BvhClip clip = ZeroPoseClip(LoadBvh(Excerpt(kCmu)));
  const auto r = std::make_shared<const RetargetedClip>(RetargetBvh(clip, BuiltInMocapMap("cmu")));
  EXPECT_TRUE(r->rest_is_zero_pose);
  EXPECT_EQ(r->up_axis, "+Y");
  const MocapMotion m(r, AveragePerformer());
  const PoseTruth t = AveragePerformer().Truth(m.PoseAt(0));
  // Expected, from the file alone: Y up, the body's left from the right hip to the left hip.
  const auto fk = BvhForwardKinematics(clip, -1);
  auto at = [&](const char* name) { return fk[clip.JointIndex(name)].position; };
  Eigen::Vector3d left = at("LeftUpLeg") - at("RightUpLeg");
  left.y() = 0;
  left.normalize();
  const Eigen::Vector3d up = Eigen::Vector3d::UnitY();
  Eigen::Matrix3d world_from_file;
  world_from_file.row(0) = left;
  world_from_file.row(1) = up.cross(left);
  world_from_file.row(2) = up;
  const MocapMap& map = BuiltInMocapMap("cmu");
  for (S s : kDirectBones) {
    const Eigen::Vector3d want =
        world_from_file * (at(MappedJoint(map, Child(s)).c_str()) - at(MappedJoint(map, s).c_str()));
    const Eigen::Vector3d got = t.joint_position[int(Child(s))] - t.joint_position[int(s)];
    EXPECT_LT(AngleDeg(got, want), 0.5) << SegmentName(s);
  }
  // A T-pose: arms straight out to the sides, the left one on +X; legs down.
  EXPECT_LT(
      AngleDeg(t.segment_end[int(S::kLeftForeArm)] - t.joint_position[int(S::kLeftArm)], Eigen::Vector3d::UnitX()), 3);
  EXPECT_LT(
      AngleDeg(t.segment_end[int(S::kRightForeArm)] - t.joint_position[int(S::kRightArm)], -Eigen::Vector3d::UnitX()),
      3);
  EXPECT_LT(AngleDeg(t.segment_end[int(S::kLeftLeg)] - t.joint_position[int(S::kLeftUpLeg)], -Eigen::Vector3d::UnitZ()),
            25);
  EXPECT_GT(t.joint_position[int(S::kLeftHand)].x(), 0.6);
  EXPECT_LT(t.joint_position[int(S::kRightHand)].x(), -0.6);
  // The trunk upright, the head on top.
  EXPECT_LT(AngleDeg(t.head_top - t.joint_position[int(S::kHips)], Eigen::Vector3d::UnitZ()), 5);
  EXPECT_NEAR(AveragePerformer().SoleHeight(m.PoseAt(0)), 0.0, 1e-6);
}

// Every frame: each limb bone of the performer points as the source's, in the simulator's axes.
TEST(MocapRetarget, BonesPointAsTheSourceBonesInEveryFrame) {
  for (const char* name : {kCmu, kCc, kDaz}) {
    const BvhClip clip = LoadBvh(Excerpt(name));
    const MocapMap& map = ChooseMocapMap(clip);
    const auto r = std::make_shared<const RetargetedClip>(RetargetBvh(clip, map));
    EXPECT_EQ(r->rest_is_zero_pose, std::string(name) != kCc) << name;  // the CC zero pose is no posture
    const MocapMotion m(r, AveragePerformer());
    double worst = 0;
    for (int f = 0; f < clip.frame_count; ++f) {
      const auto fk = BvhForwardKinematics(clip, f);
      const PoseTruth t = AveragePerformer().Truth(m.PoseAt(f * clip.frame_time));
      for (S s : kDirectBones) {
        const Eigen::Vector3d want = r->world_from_source * (fk[clip.JointIndex(MappedJoint(map, Child(s)))].position -
                                                             fk[clip.JointIndex(MappedJoint(map, s))].position);
        worst = std::max(worst, AngleDeg(t.joint_position[int(Child(s))] - t.joint_position[int(s)], want));
      }
    }
    EXPECT_LT(worst, 0.5) << name;
  }
}

TEST(MocapRetarget, WalkMovesForwardWithAlternatingFeetOnTheFloor) {
  const auto r = LoadMocapClip(Excerpt(kCc));
  const Performer& p = AveragePerformer();
  const MocapMotion m(r, p);
  const int frames = m.FrameCount(30);
  ASSERT_EQ(frames, 40);
  std::vector<Eigen::Vector3d> left, right, root;
  double lowest = 1e9, highest = -1e9;
  for (int n = 0; n < 3 * (frames - 1) + 1; ++n) {  // 90 fps: between the clip's frames too
    const SimPose pose = m.PoseAt(n / 90.0);
    const double sole = p.SoleHeight(pose);
    lowest = std::min(lowest, sole);
    highest = std::max(highest, sole);
    if (n % 3) continue;
    const PoseTruth t = p.Truth(pose);
    left.push_back(t.joint_position[int(S::kLeftFoot)]);
    right.push_back(t.joint_position[int(S::kRightFoot)]);
    root.push_back(pose.root_position);
  }
  std::printf("walk: lowest sole %.1f mm, highest %.1f mm over %d frames at 90 fps\n", 1000 * lowest, 1000 * highest,
              3 * (frames - 1) + 1);
  EXPECT_GT(lowest, -0.001);  // no sole below the floor
  EXPECT_LT(highest, 0.001);  // none floating: a foot is always down in a walk
  // Forward: the performer faces -Y at the start and walks that way, about 1.2 m/s.
  const double forward = root.front().y() - root.back().y();
  EXPECT_GT(forward, 0.8);
  EXPECT_LT(std::abs(root.back().x() - root.front().x()), 0.3 * forward);
  // Alternating feet: each ankle rises at least 5 cm in swing and comes back down; the lower foot changes.
  auto low = [](const std::vector<Eigen::Vector3d>& v) {
    double z = 1e9;
    for (const auto& a : v) z = std::min(z, a.z());
    return z;
  };
  const double lz = low(left), rz = low(right);
  int changes = 0, lower = 0;
  double left_up = 0, right_up = 0;
  for (std::size_t i = 0; i < left.size(); ++i) {
    left_up = std::max(left_up, left[i].z() - lz);
    right_up = std::max(right_up, right[i].z() - rz);
    const double d = (left[i].z() - lz) - (right[i].z() - rz);
    const int now = d > 0.02 ? 1 : d < -0.02 ? -1 : 0;
    if (now != 0 && lower != 0 && now != lower) ++changes;
    if (now != 0) lower = now;
  }
  EXPECT_GT(left_up, 0.05);
  EXPECT_GT(right_up, 0.05);
  EXPECT_GE(changes, 2);
  // Foot sliding: the horizontal speed of an ankle while it is within 1 cm of its lowest (stance).
  double slide_sum = 0, slide_max = 0;
  int stance = 0;
  for (const auto* foot : {&left, &right}) {
    const double z0 = low(*foot);
    for (std::size_t i = 1; i < foot->size(); ++i)
      if ((*foot)[i].z() - z0 < 0.01 && (*foot)[i - 1].z() - z0 < 0.01) {
        const double v = ((*foot)[i] - (*foot)[i - 1]).head<2>().norm() * 30;
        slide_sum += v, slide_max = std::max(slide_max, v), ++stance;
      }
  }
  ASSERT_GT(stance, 5);
  std::printf("walk: stance ankle speed mean %.3f m/s, max %.3f m/s over %d stance steps (walking at %.2f m/s)\n",
              slide_sum / stance, slide_max, stance, forward / ((frames - 1) / 30.0));
  EXPECT_LT(slide_sum / stance, 0.25);
}

TEST(MocapRetarget, LeftStaysLeft) {
  // At zero heading (the start) the left hand and foot are on +X, as in every simulator motion.
  for (const char* name : {kCmu, kCc, kDaz}) {
    const MocapMotion m(LoadMocapClip(Excerpt(name)), AveragePerformer());
    const PoseTruth t = AveragePerformer().Truth(m.PoseAt(0));
    EXPECT_GT(t.joint_position[int(S::kLeftUpLeg)].x(), t.joint_position[int(S::kRightUpLeg)].x()) << name;
    EXPECT_GT(t.joint_position[int(S::kLeftArm)].x(), t.joint_position[int(S::kRightArm)].x()) << name;
    EXPECT_GT(t.joint_position[int(S::kLeftHand)].x(), t.joint_position[int(S::kRightHand)].x()) << name;
    // Facing -Y: the toes are in front of the ankles.
    for (S foot : {S::kLeftFoot, S::kRightFoot})
      EXPECT_LT(t.segment_end[int(foot)].y(), t.joint_position[int(foot)].y()) << name;
  }
}

TEST(MocapRetarget, RotationsStayNearTheJointLimits) {
  for (const char* name : {kCmu, kCc, kDaz}) {
    const MocapMotion m(LoadMocapClip(Excerpt(name)), AveragePerformer());
    const JointLimitExcess e = MeasureJointLimits(m, 30, m.FrameCount(30));
    std::printf("%s: %s\n", name, e.Summary().c_str());
    EXPECT_EQ(e.rotations, m.FrameCount(30) * kSimSegmentCount);
    EXPECT_LT(double(e.outside) / e.rotations, 0.02) << name;
    EXPECT_LT(e.worst_deg, 15) << name << ": " << SegmentName(e.worst_segment);
  }
}

TEST(MocapRetarget, ResamplesBySlerpWithStartAndDuration) {
  const BvhClip clip = LoadBvh(Excerpt(kCc));
  const MocapMap& map = ChooseMocapMap(clip);
  const auto whole = std::make_shared<const RetargetedClip>(RetargetBvh(clip, map));
  const MocapMotion m(whole, AveragePerformer());
  const double ft = clip.frame_time;
  // Half-way between two frames: half the rotation from either.
  for (int k : {3, 17, 30}) {
    const SimPose a = m.PoseAt(k * ft), b = m.PoseAt((k + 1) * ft), mid = m.PoseAt((k + 0.5) * ft);
    for (int s = 1; s < kSimSegmentCount; ++s) {
      const double ab = a.local_rotation[s].angularDistance(b.local_rotation[s]);
      EXPECT_NEAR(a.local_rotation[s].angularDistance(mid.local_rotation[s]), 0.5 * ab, 1e-9);
      EXPECT_NEAR(b.local_rotation[s].angularDistance(mid.local_rotation[s]), 0.5 * ab, 1e-9);
    }
  }
  // A start time shifts the clip; joint angles (all but the root's heading) are the same.
  RetargetOptions o;
  o.start_seconds = 10 * ft;
  o.duration_seconds = 0.5;
  const auto part = std::make_shared<const RetargetedClip>(RetargetBvh(clip, map, o));
  EXPECT_EQ(part->FrameCount(30), 16);
  EXPECT_NEAR(part->duration, 0.5, 1e-12);
  const MocapMotion mp(part, AveragePerformer());
  for (double t : {0.0, 0.21, 0.5}) {
    const SimPose x = mp.PoseAt(t), y = m.PoseAt(o.start_seconds + t);
    for (int s = 1; s < kSimSegmentCount; ++s)
      EXPECT_LT(x.local_rotation[s].angularDistance(y.local_rotation[s]), 1e-9);
  }
  // At 60 fps, twice the frames.
  EXPECT_EQ(whole->FrameCount(60), 2 * (whole->FrameCount(30) - 1) + 1);
  o.start_seconds = 2.0;
  EXPECT_THROW(RetargetBvh(clip, map, o), InputError);  // the excerpt is 1.3 s long
  o.start_seconds = 1.0;
  EXPECT_THROW(RetargetBvh(clip, map, o), InputError);  // 0.5 s from 1.0 s: beyond the end
  o.duration_seconds = -1;
  EXPECT_NO_THROW(RetargetBvh(clip, map, o));
}

struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& name) {
    path = fs::temp_directory_path() / ("hullcap_mocap_test_" + name + "_" + std::to_string(::getpid()));
    fs::remove_all(path);
  }
  ~TempDir() { fs::remove_all(path); }
};

TEST(MocapRetarget, SimulateWritesTheRetargetedPoseAsGroundTruth) {
  TempDir dir("session");
  SimulateOptions o;
  o.out_dir = dir.path.string();
  RingRigOptions ro;
  ro.width = 80;
  ro.height = 60;
  ro.cameras_per_ring = 4;
  o.rig = MakeRingRig(ro);
  o.frame_count = -1;
  o.clean_plate_frames = 0;
  o.truth_voxel_size = 0;
  o.write_true_silhouettes = false;
  o.performer.mesh_cell = 0.02;
  RetargetOptions r;
  r.start_seconds = 0.4;
  r.duration_seconds = 2 / 30.0;
  o.mocap = LoadMocapClip(Excerpt(kCc), "auto", r);
  Simulate(o);
  std::ifstream truth(dir.path / "ground_truth" / "truth.json");
  const nlohmann::json j = nlohmann::json::parse(truth);
  EXPECT_EQ(j["motion"], "bvh");
  EXPECT_EQ(j["mocap"]["map"], "cc");
  EXPECT_EQ(j["frame_count"], 3);
  // joints.csv holds the performer's truth for the retargeted pose, placed at the volume's centre.
  const Performer performer(o.performer);
  const MocapMotion m(o.mocap, performer);
  SimPose pose = m.PoseAt(2 / 30.0);
  pose.root_position.head<2>() += o.rig.capture_volume.Centre().head<2>();
  const PoseTruth t = performer.Truth(pose);
  std::ifstream joints(dir.path / "ground_truth" / "joints.csv");
  std::string line;
  int checked = 0;
  while (std::getline(joints, line)) {
    if (line.rfind("2,", 0) != 0) continue;
    std::stringstream ss(line);
    std::string frame, name, x, y, z;
    std::getline(ss, frame, ','), std::getline(ss, name, ','), std::getline(ss, x, ','), std::getline(ss, y, ','),
        std::getline(ss, z, ',');
    for (int s = 0; s < kSimSegmentCount; ++s)
      if (name == SegmentName(S(s))) {
        EXPECT_NEAR(std::stod(x), t.joint_position[s].x(), 2e-6) << name;
        EXPECT_NEAR(std::stod(y), t.joint_position[s].y(), 2e-6) << name;
        EXPECT_NEAR(std::stod(z), t.joint_position[s].z(), 2e-6) << name;
        ++checked;
      }
  }
  EXPECT_EQ(checked, kSimSegmentCount);
}

// The full clips, when a folder of them is at hand: HULLCAP_MOCAP_DIR, or ../shared/mocap beside
// the repository.
TEST(MocapRetarget, FullClipsOfEveryNaming) {
  std::string dir = std::getenv("HULLCAP_MOCAP_DIR") ? std::getenv("HULLCAP_MOCAP_DIR") : "";
  if (dir.empty()) dir = std::string(HULLCAP_SOURCE_DIR) + "/../shared/mocap";
  if (!fs::is_directory(dir)) GTEST_SKIP() << "no motion-capture folder at " << dir << " (set HULLCAP_MOCAP_DIR)";
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".bvh") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  ASSERT_FALSE(files.empty()) << dir;
  std::map<std::string, int> namings;
  const Performer& p = AveragePerformer();
  int all_rotations = 0, all_outside = 0;
  for (const fs::path& f : files) {
    const BvhClip clip = LoadBvh(f.string());
    const MocapMap& map = ChooseMocapMap(clip);
    ++namings[map.name];
    const std::string stem = f.stem().string();
    const std::string expected = stem.find("_ccrig") != std::string::npos ? "cc"
                                 : stem.find("_daz") != std::string::npos ? "daz"
                                                                          : "cmu";
    EXPECT_EQ(map.name, expected) << stem;
    const MocapMotion m(std::make_shared<const RetargetedClip>(RetargetBvh(clip, map)), p);
    const int frames = m.FrameCount(30);
    double lowest = 1e9;
    int upright = 0;
    for (int n = 0; n < frames; ++n) {
      const SimPose pose = m.PoseAt(n / 30.0);
      lowest = std::min(lowest, p.SoleHeight(pose));
      const PoseTruth t = p.Truth(pose);
      upright += t.head_top.z() > t.joint_position[int(S::kHips)].z() + 0.3;
    }
    const JointLimitExcess e = MeasureJointLimits(m, 30, frames);
    all_rotations += e.rotations;
    all_outside += e.outside;
    std::printf("%-40s %-3s %4d frames, up %s, %s; lowest sole %.1f mm; %s\n", stem.c_str(), map.name.c_str(), frames,
                m.clip().up_axis.c_str(), m.clip().rest_is_zero_pose ? "zero-pose rest" : "rest from frames",
                1000 * lowest, e.Summary().c_str());
    EXPECT_GT(lowest, -0.001) << stem;
    EXPECT_GE(upright, 0.95 * frames) << stem;
    // Walking stays within the limits; dances and jumps go beyond the simulator's table (reported above).
    if (stem.find("walk") != std::string::npos) EXPECT_LT(double(e.outside) / e.rotations, 0.03) << stem;
  }
  std::printf("all clips: %d of %d rotations (%.2f%%) beyond a joint limit by more than 1 deg\n", all_outside,
              all_rotations, 100.0 * all_outside / all_rotations);
  EXPECT_EQ(namings.size(), 3u) << "clips of all three namings";
}

}  // namespace
}  // namespace hullcap::sim
