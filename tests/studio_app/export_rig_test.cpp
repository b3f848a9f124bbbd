// The rig of the animation exports and the avatar bound to it: joint-name profiles, derived
// clavicles and toes, rest poses, smooth skin weights and the decimated avatar surface, on the
// synthetic 17-joint body in random poses.
#include "carve/mesh_topology.h"
#include "common/input_error.h"
#include "skeleton/forward_kinematics.h"
#include "tests/support/synthetic_body.h"
#include "studio_app/export/avatar_mesh.h"
#include "studio_app/export/avatar_rig.h"
#include "studio_app/export/export_rig.h"
#include "studio_app/export/skin_weights.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>

namespace hullcap::exporting {
namespace {

// The clip of hullcap export (app_motion_export.cpp) for the synthetic body in random poses.
AnimationClip ClipOf(const SyntheticBody& body, int frames, std::uint32_t seed) {
  const KinematicModel& km = body.model;
  AnimationClip clip;
  clip.fps = 25;
  clip.forward = km.world_from_fixed_neutral(0).linear().col(0);
  for (int j = 0; j < km.JointCount(); ++j) {
    ClipJoint cj;
    cj.name = km.name(j);
    cj.parent = km.parent(j);
    cj.rest_position = km.world_from_fixed_neutral(j).translation();
    cj.rest_end = km.world_from_fixed_neutral(j) * km.BoneEndLocal(j);
    clip.joints.push_back(cj);
  }
  std::mt19937 rng(seed);
  for (int f = 0; f < frames; ++f) {
    const std::vector<Eigen::Isometry3d> w = ForwardKinematics(km, RandomPose(body, RandomPoseOptions{}, rng));
    ClipFrame cf;
    cf.frame = f;
    cf.root_position = w[0].translation();
    for (int j = 0; j < km.JointCount(); ++j)
      cf.world_rotation.emplace_back(w[std::size_t(j)].linear() * km.world_from_fixed_neutral(j).linear().transpose());
    clip.frames.push_back(cf);
  }
  return clip;
}

// Worst distance between the same-named joints of two clips over every frame.
double WorstJointDistance(const AnimationClip& a, const AnimationClip& b) {
  double worst = 0;
  for (std::size_t f = 0; f < a.frames.size(); ++f) {
    const auto pa = a.JointPositions(a.frames[f]), pb = b.JointPositions(b.frames[f]);
    for (std::size_t j = 0; j < a.joints.size(); ++j) {
      const int k = b.Find(a.joints[j].name);
      if (k >= 0) worst = std::max(worst, (pa[j] - pb[std::size_t(k)]).norm());
    }
  }
  return worst;
}

const SyntheticBody& Body() {
  static const SyntheticBody body = MakeSyntheticBody();
  return body;
}

TEST(JointNameProfiles, EveryProfileNamesEveryExportedJointOnce) {
  const AnimationClip clip = AddClaviclesAndToes(ClipOf(Body(), 1, 1)).clip;
  ASSERT_EQ(JointNameProfileNames().size(), 4u);
  for (const std::string& name : JointNameProfileNames()) {
    const JointNameProfile p = LoadJointNameProfile(name);
    EXPECT_EQ(p.name, name);
    EXPECT_FALSE(p.description.empty()) << name;
    const AnimationClip renamed = RenameJoints(clip, p);
    std::set<std::string> names;
    for (const ClipJoint& j : renamed.joints) names.insert(j.name);
    EXPECT_EQ(names.size(), clip.joints.size()) << name;
  }
  // Spot checks of each convention.
  EXPECT_EQ(LoadJointNameProfile("hullcap").joints.at("LeftForeArm"), "LeftForeArm");
  EXPECT_EQ(LoadJointNameProfile("mixamo").joints.at("LeftForeArm"), "mixamorig:LeftForeArm");
  EXPECT_EQ(LoadJointNameProfile("unreal").joints.at("LeftForeArm"), "lowerarm_l");
  EXPECT_EQ(LoadJointNameProfile("unreal").joints.at("RightShoulder"), "clavicle_r");
  EXPECT_EQ(LoadJointNameProfile("humanik").joints.at("LeftToeBase"), "LeftToeBase");
  for (const auto& [from, to] : LoadJointNameProfile("mixamo").joints) EXPECT_EQ(to.rfind("mixamorig:", 0), 0u) << from;
}

TEST(JointNameProfiles, WrongProfilesAreExplained) {
  try {
    LoadJointNameProfile("maya");
    FAIL() << "an unknown profile was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'maya' is not one of hullcap, mixamo, humanik, unreal"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ParseJointNameProfile(R"({"format":"hullcap-joint-names/1","name":"x","joints":{"Hips":"A","Spine":"A"}})", "x.json"),
               InputError);
  EXPECT_THROW(ParseJointNameProfile(R"({"format":"other","name":"x","joints":{}})", "x.json"), InputError);
  JointNameProfile partial;
  partial.name = "partial";
  partial.joints = {{"Hips", "pelvis"}};
  try {
    RenameJoints(ClipOf(Body(), 1, 1), partial);
    FAIL() << "a profile missing joints was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("Spine"), std::string::npos) << e.what();
  }
}

TEST(DerivedJoints, ClaviclesAndToesMoveWithTheirParentsAndChangeNoTrackedJoint) {
  const AnimationClip tracked = ClipOf(Body(), 6, 2);
  const DerivedJointsResult d = AddClaviclesAndToes(tracked);
  ASSERT_EQ(d.clip.joints.size(), tracked.joints.size() + 4);
  EXPECT_EQ(d.derived, (std::vector<std::string>{"LeftShoulder", "RightShoulder", "LeftToeBase", "RightToeBase"}));
  EXPECT_TRUE(d.clip.Check().empty()) << d.clip.Check();
  EXPECT_LT(WorstJointDistance(tracked, d.clip), 1e-9);
  for (const char* side : {"Left", "Right"}) {
    const int clav = d.clip.Find(std::string(side) + "Shoulder"), arm = d.clip.Find(std::string(side) + "Arm");
    const int toe = d.clip.Find(std::string(side) + "ToeBase"), foot = d.clip.Find(std::string(side) + "Foot");
    ASSERT_GE(clav, 0);
    ASSERT_GE(toe, 0);
    EXPECT_EQ(d.clip.joints[std::size_t(arm)].parent, clav);
    EXPECT_EQ(d.clip.joints[std::size_t(clav)].parent, d.clip.Find("Chest"));
    EXPECT_EQ(d.clip.joints[std::size_t(toe)].parent, foot);
    // The clavicle lies between the neck base and the shoulder; the toe in front of the ankle.
    const Eigen::Vector3d neck = d.clip.joints[std::size_t(d.clip.Find("Neck"))].rest_position;
    const Eigen::Vector3d c = d.clip.joints[std::size_t(clav)].rest_position, s = d.clip.joints[std::size_t(arm)].rest_position;
    EXPECT_NEAR((c - neck).norm() + (s - c).norm(), (s - neck).norm(), 1e-9);
    const Eigen::Vector3d t = d.clip.joints[std::size_t(toe)].rest_position, a = d.clip.joints[std::size_t(foot)].rest_position;
    EXPECT_GT((t - a).dot(d.clip.forward), 0.05) << side;
    // Rigid with the parent at every frame: the distance to the parent's neighbours does not change.
    for (const ClipFrame& f : d.clip.frames) {
      const auto p = d.clip.JointPositions(f);
      EXPECT_NEAR((p[std::size_t(toe)] - p[std::size_t(foot)]).norm(), (t - a).norm(), 1e-9);
      EXPECT_NEAR((p[std::size_t(clav)] - p[std::size_t(arm)]).norm(), (s - c).norm(), 1e-9);
    }
  }
  // Adding them again changes nothing.
  EXPECT_EQ(AddClaviclesAndToes(d.clip).clip.joints.size(), d.clip.joints.size());
}

TEST(RestPose, TPoseArmsAreHorizontalBonesKeepTheirLengthsAndTheMotionIsUnchanged) {
  const AnimationClip scan = AddClaviclesAndToes(ClipOf(Body(), 6, 3)).clip;
  const Eigen::Vector3d up = scan.up, left = scan.up.cross(scan.forward).normalized();
  for (RestPose pose : {RestPose::kTPose, RestPose::kAPose, RestPose::kScan}) {
    const RestPoseResult r = WithRestPose(scan, pose);
    EXPECT_LT(WorstJointDistance(scan, r.clip), 1e-9) << RestPoseName(pose);
    for (std::size_t j = 0; j < scan.joints.size(); ++j)
      EXPECT_NEAR(r.clip.RestBoneVector(int(j)).norm(), scan.RestBoneVector(int(j)).norm(), 1e-9)
          << RestPoseName(pose) << " " << scan.joints[j].name;
    for (const char* side : {"Left", "Right"})
      for (const char* limb : {"Arm", "ForeArm", "Hand"}) {
        const std::string name = std::string(side) + limb;
        const Eigen::Vector3d b = r.clip.RestBoneVector(r.clip.Find(name)).normalized();
        const Eigen::Vector3d out = std::string(side) == "Left" ? left : Eigen::Vector3d(-left);
        const double below_deg = std::asin(std::clamp(-b.dot(up), -1.0, 1.0)) * 180 / M_PI;
        if (pose == RestPose::kTPose) {
          EXPECT_NEAR(below_deg, 0, 0.01) << name;
          EXPECT_GT(b.dot(out), 0.9999) << name;
        } else if (pose == RestPose::kAPose) {
          EXPECT_NEAR(below_deg, 45, 0.01) << name;
        } else {
          EXPECT_GT(below_deg, 20) << name << ": the scan's A-pose has the arms well below horizontal";
        }
      }
    if (pose != RestPose::kScan) {
      for (const char* leg : {"LeftUpLeg", "LeftLeg", "RightUpLeg", "RightLeg"})
        EXPECT_LT(r.clip.RestBoneVector(r.clip.Find(leg)).normalized().dot(up), -0.9999) << leg;
    }
    EXPECT_EQ(r.max_turn_deg > 1, pose != RestPose::kScan);
  }
  EXPECT_THROW(ParseRestPose("bind"), InputError);
}

TEST(SkinWeights, SumToOneUseAtMostFourJointsAndHoldTheMiddleOfAForearm) {
  const SyntheticBody& body = Body();
  const BodyTemplate tpl = MakeSyntheticTemplate(body);
  AvatarRigOptions o;
  o.mesh.target_triangles = 4000;
  const AvatarRig avatar = MakeAvatarRig(ClipOf(body, 2, 4), tpl, RestPose::kScan, "hullcap", o);
  const SkinnedMesh& m = avatar.mesh;
  const AnimationClip& clip = avatar.rig.clip;
  ASSERT_TRUE(m.Check(int(clip.joints.size())).empty()) << m.Check(int(clip.joints.size()));
  int blended = 0;
  for (std::size_t i = 0; i < m.vertices.size(); ++i) {
    float sum = 0;
    int used = 0;
    for (int k = 0; k < kMaxInfluences; ++k) {
      sum += m.weights[i][k];
      used += m.weights[i][k] > 0;
      if (k > 0) {
        EXPECT_LE(m.weights[i][k], m.weights[i][k - 1]) << "vertex " << i;
      }
    }
    EXPECT_NEAR(sum, 1.0f, 1e-6f) << "vertex " << i;
    EXPECT_LE(used, kMaxInfluences);
    blended += used > 1;
  }
  EXPECT_GT(blended, int(m.vertices.size()) / 20) << "hardly any vertex is blended across a joint";
  // Along each forearm: mid-forearm vertices belong to the forearm alone, vertices at the elbow
  // are shared with the upper arm.
  for (const char* side : {"Left", "Right"}) {
    const int fore = clip.Find(std::string(side) + "ForeArm"), upper = clip.Find(std::string(side) + "Arm");
    const Eigen::Vector3d elbow = clip.joints[std::size_t(fore)].rest_position;
    const Eigen::Vector3d bone = clip.RestBoneVector(fore);
    int mid = 0, at_elbow = 0, shared = 0;
    for (std::size_t i = 0; i < m.vertices.size(); ++i) {
      const Eigen::Vector3d v = m.vertices[i].cast<double>() - elbow;
      const double t = v.dot(bone) / bone.squaredNorm();
      const double radial = (v - t * bone).norm();
      if (radial > 0.08) continue;
      if (t > 0.4 && t < 0.6) {
        ++mid;
        EXPECT_EQ(m.joints[i][0], fore) << side << " mid-forearm vertex " << i;
        EXPECT_GT(m.weights[i][0], 0.999f) << side << " mid-forearm vertex " << i;
      }
      if (std::abs(t) < 0.03) {
        ++at_elbow;
        bool has_upper = false, has_fore = false;
        for (int k = 0; k < kMaxInfluences; ++k) {
          has_upper |= m.joints[i][k] == upper && m.weights[i][k] > 0.1f;
          has_fore |= m.joints[i][k] == fore && m.weights[i][k] > 0.1f;
        }
        shared += has_upper && has_fore;
      }
    }
    EXPECT_GT(mid, 5) << side;
    EXPECT_GT(at_elbow, 3) << side;
    EXPECT_GT(shared, at_elbow / 2) << side << ": the elbow is not blended";
  }
}

double LongestEdge(const std::vector<Eigen::Vector3f>& v, const std::vector<Eigen::Vector3i>& t) {
  double longest = 0;
  for (const Eigen::Vector3i& tri : t)
    for (int k = 0; k < 3; ++k) longest = std::max(longest, double((v[std::size_t(tri[k])] - v[std::size_t(tri[(k + 1) % 3])]).norm()));
  return longest;
}

TEST(AvatarMesh, StraySegmentPatchesJoinTheirSurroundingsAndTheTPoseDoesNotTear) {
  const BodyTemplate tpl = MakeSyntheticTemplate(Body());
  AvatarMeshOptions o;
  o.target_triangles = 4000;
  AvatarMesh m = BuildAvatarMesh(tpl, o);
  EXPECT_EQ(MergeSegmentIslands(&m), 0) << "the synthetic body's segments are one patch each";
  // A hand touching the thigh in the scan: a patch of a forearm's vertices labelled with a thigh.
  const int fore = tpl.model.Find("LeftForeArm"), thigh = tpl.model.Find("LeftUpLeg");
  const Eigen::Vector3d elbow = tpl.model.world_from_fixed_neutral(fore).translation();
  const Eigen::Vector3d wrist = tpl.model.world_from_fixed_neutral(tpl.model.Find("LeftHand")).translation();
  const Eigen::Vector3f mid = (0.5 * (elbow + wrist)).cast<float>();
  std::vector<int> stray;
  for (std::size_t i = 0; i < m.vertices.size(); ++i)
    if (m.segment[i] == fore && (m.vertices[i] - mid).norm() < 0.07f && (m.vertices[i] - mid).cast<double>().dot(tpl.forward) > 0.01)
      stray.push_back(int(i));  // a patch on the forearm's front
  ASSERT_GE(stray.size(), 3u);
  for (int i : stray) m.segment[std::size_t(i)] = thigh;
  EXPECT_EQ(MergeSegmentIslands(&m), int(stray.size()));
  for (int i : stray) EXPECT_EQ(m.segment[std::size_t(i)], fore) << "vertex " << i;
  // Bound and turned to the T-pose, no triangle is stretched: the longest edge stays that of the scan's mesh.
  const AvatarRig rig = MakeAvatarRig(ClipOf(Body(), 1, 5), tpl, RestPose::kTPose, "hullcap", [] {
    AvatarRigOptions a;
    a.mesh.target_triangles = 4000;
    return a;
  }());
  EXPECT_LT(LongestEdge(rig.mesh.vertices, rig.mesh.triangles), 2.0 * LongestEdge(rig.surface.vertices, rig.surface.triangles));
}

TEST(AvatarMesh, DecimationMeetsTheTriangleBudgetAndKeepsTheSurfaceClosed) {
  const BodyTemplate tpl = MakeSyntheticTemplate(Body());
  AvatarMeshOptions all;
  all.target_triangles = 0;
  const AvatarMesh full = BuildAvatarMesh(tpl, all);
  ASSERT_TRUE(full.watertight) << full.Summary();
  ASSERT_GT(full.triangles.size(), 10000u) << full.Summary();
  for (int target : {6000, 2000}) {
    AvatarMeshOptions o;
    o.target_triangles = target;
    const AvatarMesh d = DecimateAvatarMesh(full, o);
    EXPECT_LE(int(d.triangles.size()), target) << d.Summary();
    EXPECT_GE(int(d.triangles.size()), target * 9 / 10) << d.Summary();
    HullMesh h;
    h.vertices = d.vertices;
    h.triangles = d.triangles;
    const MeshTopology t = AnalyseMesh(h);
    EXPECT_TRUE(t.watertight()) << "boundary " << t.boundary_edges << ", non-manifold " << t.non_manifold_edges
                                << ", misoriented " << t.misoriented_edges;
    EXPECT_EQ(t.degenerate_triangles, 0);
    EXPECT_EQ(t.components, AnalyseMesh([&] { HullMesh f; f.vertices = full.vertices; f.triangles = full.triangles; return f; }()).components);
    EXPECT_GT(t.volume_m3, 0);
    // No coincident vertices left (an iso-surface's twins are merged), hardly a sliver.
    int slivers = 0;
    for (const Eigen::Vector3i& tri : d.triangles) {
      const Eigen::Vector3f a = d.vertices[std::size_t(tri[0])], b = d.vertices[std::size_t(tri[1])], c = d.vertices[std::size_t(tri[2])];
      slivers += (b - a).cross(c - a).norm() < 1e-9f;
    }
    EXPECT_LE(slivers, int(d.triangles.size()) / 1000) << slivers << " triangles of almost no area";
    std::set<std::array<float, 3>> positions;
    for (const Eigen::Vector3f& v : d.vertices) positions.insert({v.x(), v.y(), v.z()});
    EXPECT_EQ(positions.size(), d.vertices.size());
    ASSERT_EQ(d.segment.size(), d.vertices.size());
    for (int s : d.segment) ASSERT_TRUE(s >= 0 && s < tpl.model.JointCount());
  }
  // A template that has its own mesh (what hullcap scan stores): that mesh is used, with its
  // vertex segments, and decimated to the budget.
  BodyTemplate with_mesh = tpl;
  AvatarMeshOptions fine;
  fine.target_triangles = 0;
  fine.voxel_size = 0.008;
  fine.seal_voxels = 2;  // the samples are 1 cm apart: 8 mm voxels need two to close the shell
  const AvatarMesh dense = BuildAvatarMesh(tpl, fine);
  ASSERT_TRUE(dense.watertight);
  {
    HullMesh h;
    h.vertices = dense.vertices;
    h.triangles = dense.triangles;
    ASSERT_EQ(AnalyseMesh(h).components, 1);
  }
  with_mesh.mesh.vertices = dense.vertices;
  with_mesh.mesh.triangles = dense.triangles;
  with_mesh.mesh.vertex_segment = dense.segment;
  AvatarMeshOptions o;
  o.target_triangles = 3000;
  const AvatarMesh m = BuildAvatarMesh(with_mesh, o);
  EXPECT_EQ(m.source, "template mesh");
  EXPECT_EQ(m.input_triangles, int(dense.triangles.size()));
  EXPECT_LE(int(m.triangles.size()), 3000) << m.Summary();
  EXPECT_GE(int(m.triangles.size()), 2700) << m.Summary();
  EXPECT_TRUE(m.watertight) << m.Summary();
  AvatarMeshOptions bad;
  bad.target_triangles = 50;
  EXPECT_THROW(BuildAvatarMesh(tpl, bad), InputError);
}

}  // namespace
}  // namespace hullcap::exporting
