// Shared by bench_icp and icp_accuracy: a body template built from the simulator's ground truth (the
// true joint centres of the scan pose, the hinges' axes across their bend, and a hull surface
// segmented by the skin's true vertex labels),
// standing in for the template builder where a figure must not depend on it; and the template's
// pose nearest a frame's true joint centres.
#pragma once

#include "carve/hull_surface.h"
#include "icp/dof_shifting.h"
#include "icp/point_tree.h"
#include "common/atomic_file.h"
#include "common/input_error.h"
#include "sim/motion.h"
#include "sim/occupancy.h"
#include "sim/performer.h"
#include "skeleton/body_template.h"
#include "skeleton/humanoid.h"
#include "skeleton/kinematic_model.h"

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include <map>
#include <string>
#include <vector>

namespace hullcap::bench {

// The humanoid joint of each simulator segment (the clavicles move with the chest).
inline int HumanoidJointOfSimSegment(int s) {
  using S = sim::SimSegment;
  switch (S(s)) {
    case S::kLeftShoulder:
    case S::kRightShoulder: return int(HumanoidJoint::kChest);
    default: break;
  }
  const std::string name = sim::SegmentName(S(s));
  for (int j = 0; j < kHumanoidJointCount; ++j)
    if (name == HumanoidJointName(HumanoidJoint(j))) return j;
  return int(HumanoidJoint::kChest);
}

inline int SimSegmentOfHumanoidJoint(int j) {
  for (int s = 0; s < sim::kSimSegmentCount; ++s)
    if (std::string(sim::SegmentName(sim::SimSegment(s))) == HumanoidJointName(HumanoidJoint(j))) return s;
  return -1;
}

// The performer of a simulated session, from ground_truth/truth.json.
inline sim::PerformerOptions PerformerFromTruth(const std::string& truth_json) {
  const nlohmann::json t = nlohmann::json::parse(ReadFile(truth_json));
  sim::PerformerOptions o;
  const nlohmann::json& p = t.at("performer");
  o.height = p.at("height").get<double>();
  o.build = p.at("build").get<double>();
  o.seed = p.at("seed").get<std::uint32_t>();
  o.clothing = sim::ParseClothing(p.at("clothing").get<std::string>());
  if (p.contains("mesh_cell")) o.mesh_cell = p.at("mesh_cell").get<double>();
  if (p.contains("proportions")) {  // a corpus performer: surveyed proportions
    const nlohmann::json& r = p.at("proportions");
    sim::BodyProportions& b = o.proportions;
    const std::map<std::string, double*> field = {
        {"upper_arm", &b.upper_arm}, {"forearm", &b.forearm},     {"hand", &b.hand},
        {"thigh", &b.thigh},         {"shank", &b.shank},         {"foot", &b.foot},
        {"trunk", &b.trunk},         {"neck", &b.neck},           {"head", &b.head},
        {"shoulder_width", &b.shoulder_width}, {"hip_width", &b.hip_width}, {"trunk_depth", &b.trunk_depth},
        {"limb_girth", &b.limb_girth}, {"torso_girth", &b.torso_girth}};
    for (const auto& [name, value] : field)
      if (r.contains(name)) *value = r.at(name).get<double>();
  }
  return o;
}

// The scan pose of a simulated scan session as its truth.json records it (the default pose when
// it records none).
inline sim::ScanPoseOptions ScanPoseFromTruth(const std::string& truth_json) {
  const nlohmann::json t = nlohmann::json::parse(ReadFile(truth_json));
  sim::ScanPoseOptions o;
  if (!t.contains("scan_pose")) return o;
  const nlohmann::json& p = t.at("scan_pose");
  const std::map<std::string, double*> field = {
      {"arm_abduction_deg", &o.arm_abduction_deg}, {"arm_flexion_deg", &o.arm_flexion_deg},
      {"arm_rotation_deg", &o.arm_rotation_deg},   {"elbow_flexion_deg", &o.elbow_flexion_deg},
      {"hip_abduction_deg", &o.hip_abduction_deg}, {"knee_flexion_deg", &o.knee_flexion_deg},
      {"lean_deg", &o.lean_deg},                   {"side_lean_deg", &o.side_lean_deg},
      {"turn_deg", &o.turn_deg},                   {"asymmetry", &o.asymmetry}};
  for (const auto& [name, value] : field)
    if (p.contains(name)) *value = p.at(name).get<double>();
  return o;
}

// Hinge axes across a bent scan's bend: the template builder's own (skeleton/humanoid.h).
using ::hullcap::HingeAxesAcrossTheBend;

// Ground-truth template: skeleton from the true joint centres of `pose` (standard humanoid layout,
// frames and limits), surface = the given hull points, each labelled by the segment of its nearest
// skin vertex.
inline BodyTemplate GroundTruthTemplate(const sim::Performer& performer, const sim::SimPose& pose,
                                        const std::vector<Eigen::Vector3f>& points,
                                        const std::vector<Eigen::Vector3f>& normals, const std::string& source) {
  const sim::PoseTruth truth = performer.Truth(pose);
  using S = sim::SimSegment;
  HumanoidLandmarks lm;
  for (int j = 0; j < kHumanoidJointCount; ++j) lm.joint_centre[j] = truth.joint_position[SimSegmentOfHumanoidJoint(j)];
  lm.head_top = truth.head_top;
  lm.left_hand_end = truth.segment_end[int(S::kLeftHand)];
  lm.right_hand_end = truth.segment_end[int(S::kRightHand)];
  lm.left_toe = truth.segment_end[int(S::kLeftFoot)];
  lm.right_toe = truth.segment_end[int(S::kRightFoot)];
  lm.up = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d left = truth.joint_position[int(S::kLeftUpLeg)] - truth.joint_position[int(S::kRightUpLeg)];
  lm.forward = left.cross(lm.up).normalized();
  BodyTemplate body;
  body.model = HingeAxesAcrossTheBend(BuildHumanoidModel(lm));
  body.forward = lm.forward;
  body.up = lm.up;
  const sim::TriangleMesh mesh = performer.PosedMesh(pose);
  const PointTree tree(mesh.vertices);
  const std::vector<int>& label = performer.VertexSegment();
  for (std::size_t i = 0; i < points.size(); ++i) {
    float d2;
    const int v = tree.Nearest(points[i], 1.0f, &d2);
    if (v < 0) continue;
    body.surface.positions.push_back(points[i]);
    body.surface.normals.push_back(normals[i].normalized());
    body.surface.segment.push_back(HumanoidJointOfSimSegment(label[v]));
  }
  body.provenance.scan_session = source;
  body.provenance.builder = "ground-truth template (simulator joint centres and skin labels)";
  body.provenance.notes = "ground truth, not the template builder";
  const std::string problem = body.Check();
  if (!problem.empty()) throw InputError("ground-truth template: " + problem);
  return body;
}

// The ground-truth template of the default performer's scan: the true joint centres of its scan pose
// and the surface of its true hull on a `voxel` grid over the default capture volume.
inline BodyTemplate DefaultScanTruthTemplate(double voxel = 0.01) {
  const sim::Performer performer{sim::PerformerOptions{}};
  const sim::SimPose scan = sim::MotionPose(sim::Motion::kScanPose, performer, 0);
  OccupancyGrid occ;
  occ.grid = VoxelGrid::Over(CaptureVolume{}, voxel);
  occ.occupied = sim::TrueOccupancy(performer.PosedMesh(scan), occ.grid);
  const SurfaceCloud surface = ExtractSurface(occ);
  return GroundTruthTemplate(performer, scan, surface.points, surface.normals, "true scan");
}

// The pose of `km` nearest the true joint centres of one frame (world metres by joint name): every
// joint turned, parents first, so that its bones point at its children's true centres (Kabsch over
// the children; one child fixes the direction, not the twist); then the surplus DOFs shifted as the
// tracker does. Used to start a fit at the truth, which separates a search that missed from a score
// that preferred a wrong pose.
inline BodyPose PoseFromTruthJoints(const KinematicModel& km, const std::map<std::string, Eigen::Vector3d>& truth) {
  const int n = km.JointCount();
  std::vector<Eigen::Isometry3d> world(n, Eigen::Isometry3d::Identity());
  std::vector<Eigen::Matrix3d> world_R(n, Eigen::Matrix3d::Identity());
  auto at = [&](int j) { return truth.at(km.name(j)); };
  for (int j : km.BreadthFirstOrder()) {
    const Eigen::Isometry3d neutral =
        j == 0 ? km.world_from_fixed_neutral(0) : world[km.parent(j)] * km.parent_from_fixed(j);
    std::vector<Eigen::Vector3d> from, to;
    for (int c : km.children(j)) {
      if (!truth.count(km.name(c)) || !truth.count(km.name(j))) continue;
      from.push_back(km.parent_from_fixed(c).translation().normalized());
      to.push_back(neutral.linear().transpose() * (at(c) - at(j)).normalized());
    }
    Eigen::Matrix3d M = Eigen::Matrix3d::Identity();
    if (from.size() == 1) {
      M = Eigen::Quaterniond::FromTwoVectors(from[0], to[0]).toRotationMatrix();
    } else if (from.size() > 1) {
      Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
      for (std::size_t k = 0; k < from.size(); ++k) H += to[k] * from[k].transpose();
      Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
      Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
      D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1 : 1;
      M = svd.matrixU() * D * svd.matrixV().transpose();
    }
    world[j] = neutral;
    world[j].linear() = neutral.linear() * M;
    if (j == 0 && truth.count(km.name(0))) world[0].translation() = at(0);
    world_R[j] = world[j].linear();
  }
  return ShiftDofsToParents(km, world[0].translation(), world_R);
}

}  // namespace hullcap::bench
