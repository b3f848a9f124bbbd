// BVH export checked by an independent reader: a small generic BVH parser written here from the
// format's description (any channel order, End Sites), whose forward kinematics must reproduce the
// clip's joint positions.
#include "studio_app/export/bvh_writer.h"
#include "studio_app/export/motion_tables.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>

namespace hullcap::exporting {
namespace {

struct ParsedJoint {
  std::string name;
  int parent = -1;
  Eigen::Vector3d offset;
  std::vector<std::string> channels;
};

struct ParsedBvh {
  std::vector<ParsedJoint> joints;
  int frames = 0;
  double frame_time = 0;
  std::vector<std::vector<double>> motion;
};

ParsedBvh ParseBvh(const std::string& text) {
  std::istringstream in(text);
  ParsedBvh bvh;
  std::string tok;
  std::vector<int> stack;
  int pending = -1;
  bool in_end_site = false;
  while (in >> tok) {
    if (tok == "ROOT" || tok == "JOINT") {
      ParsedJoint j;
      in >> j.name;
      j.parent = stack.empty() ? -1 : stack.back();
      bvh.joints.push_back(j);
      pending = int(bvh.joints.size()) - 1;
    } else if (tok == "End") {
      in >> tok;  // Site
      in_end_site = true;
    } else if (tok == "{") {
      if (in_end_site) {
        stack.push_back(-2);
      } else {
        stack.push_back(pending);
      }
    } else if (tok == "}") {
      if (stack.back() == -2) in_end_site = false;
      stack.pop_back();
    } else if (tok == "OFFSET") {
      Eigen::Vector3d o;
      in >> o.x() >> o.y() >> o.z();
      if (!in_end_site) bvh.joints[stack.back()].offset = o;
    } else if (tok == "CHANNELS") {
      int n;
      in >> n;
      for (int i = 0; i < n; ++i) {
        in >> tok;
        bvh.joints[stack.back()].channels.push_back(tok);
      }
    } else if (tok == "MOTION") {
      in >> tok >> bvh.frames;       // Frames: N
      in >> tok >> tok >> bvh.frame_time;  // Frame Time: t
      std::size_t nch = 0;
      for (const auto& j : bvh.joints) nch += j.channels.size();
      for (int f = 0; f < bvh.frames; ++f) {
        std::vector<double> row(nch);
        for (double& v : row) in >> v;
        bvh.motion.push_back(row);
      }
    }
  }
  return bvh;
}

Eigen::Matrix3d AxisRotation(char axis, double deg) {
  const double r = deg * 3.14159265358979323846 / 180.0;
  const Eigen::Vector3d a = axis == 'X' ? Eigen::Vector3d::UnitX() : axis == 'Y' ? Eigen::Vector3d::UnitY()
                                                                                  : Eigen::Vector3d::UnitZ();
  return Eigen::AngleAxisd(r, a).toRotationMatrix();
}

// World positions (BVH units and axes) of every joint at a frame.
std::vector<Eigen::Vector3d> Fk(const ParsedBvh& bvh, int frame) {
  std::vector<Eigen::Matrix3d> R(bvh.joints.size());
  std::vector<Eigen::Vector3d> p(bvh.joints.size());
  std::size_t c = 0;
  for (std::size_t j = 0; j < bvh.joints.size(); ++j) {
    const ParsedJoint& pj = bvh.joints[j];
    Eigen::Matrix3d local = Eigen::Matrix3d::Identity();
    Eigen::Vector3d pos = pj.offset;
    for (const std::string& ch : pj.channels) {
      const double v = bvh.motion[frame][c++];
      if (ch.find("position") != std::string::npos) {
        pos[ch[0] - 'X'] += v;
      } else {
        local = local * AxisRotation(ch[0], v);
      }
    }
    if (pj.parent < 0) {
      R[j] = local;
      p[j] = pos;
    } else {
      R[j] = R[pj.parent] * local;
      p[j] = p[pj.parent] + R[pj.parent] * pos;
    }
  }
  return p;
}

AnimationClip TestClip(int frames) {
  AnimationClip clip;
  clip.fps = 30.0;
  // A small arm-and-leg skeleton, world Z up, metres.
  clip.joints = {{"Hips", -1, {0, 0, 1.0}, {}},
                 {"Spine", 0, {0, 0, 1.2}, {}},
                 {"Head", 1, {0, 0, 1.6}, {0, 0, 1.8}},
                 {"LeftArm", 1, {0.2, 0, 1.45}, {}},
                 {"LeftForeArm", 3, {0.2, 0, 1.15}, {0.2, 0, 0.9}},
                 {"LeftUpLeg", 0, {0.1, 0, 0.95}, {}},
                 {"LeftLeg", 5, {0.1, 0.02, 0.5}, {0.1, 0.1, 0.05}}};
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, 0.5);
  for (int f = 0; f < frames; ++f) {
    ClipFrame cf;
    cf.frame = f;
    cf.root_position = Eigen::Vector3d(0.1 * f, -0.05 * f, 1.0 + 0.01 * f);
    for (std::size_t j = 0; j < clip.joints.size(); ++j) {
      const Eigen::Vector3d aa(n(rng), n(rng), n(rng));
      cf.world_rotation.push_back(Eigen::Quaterniond(Eigen::AngleAxisd(aa.norm(), aa.normalized())));
    }
    clip.frames.push_back(cf);
  }
  return clip;
}

TEST(BvhExport, IndependentReaderReproducesJointPositions) {
  const AnimationClip clip = TestClip(12);
  const ParsedBvh bvh = ParseBvh(BvhText(clip));
  ASSERT_EQ(bvh.joints.size(), clip.joints.size());
  ASSERT_EQ(bvh.frames, 12);
  EXPECT_NEAR(bvh.frame_time, 1.0 / 30.0, 1e-7);
  for (std::size_t j = 0; j < clip.joints.size(); ++j) EXPECT_EQ(bvh.joints[j].name, clip.joints[j].name);
  double worst_cm = 0;
  for (int f = 0; f < bvh.frames; ++f) {
    const auto ref = clip.JointPositions(clip.frames[f]);
    const auto got = Fk(bvh, f);
    for (std::size_t j = 0; j < ref.size(); ++j) {
      // World (x, y, z) m -> BVH (x, z, -y) cm.
      const Eigen::Vector3d expect = 100.0 * Eigen::Vector3d(ref[j].x(), ref[j].z(), -ref[j].y());
      worst_cm = std::max(worst_cm, (got[j] - expect).norm());
    }
  }
  EXPECT_LT(worst_cm, 0.01);  // limited by the 4 written decimals of angles
}

TEST(BvhExport, RestPoseOffsetsAreBoneVectorsInCentimetresYUp) {
  const AnimationClip clip = TestClip(1);
  const ParsedBvh bvh = ParseBvh(BvhText(clip));
  // LeftForeArm hangs 0.30 m below LeftArm: BVH offset (0, -30, 0).
  EXPECT_NEAR(bvh.joints[4].offset.x(), 0.0, 1e-9);
  EXPECT_NEAR(bvh.joints[4].offset.y(), -30.0, 1e-9);
  EXPECT_NEAR(bvh.joints[4].offset.z(), 0.0, 1e-9);
  EXPECT_EQ(bvh.joints[0].channels.size(), 6u);
  EXPECT_EQ(bvh.joints[1].channels.size(), 3u);
}

TEST(BvhExport, EulerDecompositionRoundTrips) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-170, 170), v(-85, 85);
  for (int i = 0; i < 200; ++i) {
    const double a = u(rng), b = v(rng), c = u(rng);
    const Eigen::Matrix3d R = AxisRotation('Z', a) * AxisRotation('X', b) * AxisRotation('Y', c);
    const Eigen::Vector3d e = EulerZXYDegrees(R);
    const Eigen::Matrix3d back = AxisRotation('Z', e[0]) * AxisRotation('X', e[1]) * AxisRotation('Y', e[2]);
    EXPECT_LT((back - R).norm(), 1e-9);
  }
}

TEST(BvhExport, InvalidFramesHoldTheLastValidPose) {
  AnimationClip clip = TestClip(3);
  clip.frames[1].valid = false;
  const ParsedBvh bvh = ParseBvh(BvhText(clip));
  EXPECT_EQ(bvh.motion[1], bvh.motion[0]);
  BvhOptions keep;
  keep.hold_invalid_frames = false;
  EXPECT_NE(ParseBvh(BvhText(clip, keep)).motion[1], bvh.motion[0]);
}

TEST(MotionTables, CsvHasOneRowPerFrameAndJoint) {
  const AnimationClip clip = TestClip(4);
  const std::string path = (std::filesystem::temp_directory_path() / "hullcap_centres.csv").string();
  WriteJointCentresCsv(clip, path);
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "frame,joint,x,y,z");
  int rows = 0;
  while (std::getline(in, line)) ++rows;
  EXPECT_EQ(rows, 4 * int(clip.joints.size()));
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace hullcap::exporting
