// Ground truth for template-builder tests and benchmarks: a simulated performer in a pose, its true
// occupancy and surface, and the comparison of a built template with the simulator's truth
// (joint centres, bone lengths, per-point segment labels). Header-only test support.
#pragma once

#include "session/occupancy_io.h"
#include "rigs/rig.h"
#include "sim/motion.h"
#include "sim/occupancy.h"
#include "sim/performer.h"
#include "skeleton/humanoid.h"
#include "skeleton/scan/template_builder.h"

#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <unordered_map>
#include <vector>

namespace hullcap::testing {

// The simulator's segment for each humanoid joint (the clavicles have no humanoid joint).
inline sim::SimSegment SimSegmentOf(int humanoid_joint) {
  static const sim::SimSegment kMap[kHumanoidJointCount] = {
      sim::SimSegment::kHips,         sim::SimSegment::kSpine,        sim::SimSegment::kChest,
      sim::SimSegment::kNeck,         sim::SimSegment::kHead,         sim::SimSegment::kLeftArm,
      sim::SimSegment::kLeftForeArm,  sim::SimSegment::kLeftHand,     sim::SimSegment::kRightArm,
      sim::SimSegment::kRightForeArm, sim::SimSegment::kRightHand,    sim::SimSegment::kLeftUpLeg,
      sim::SimSegment::kLeftLeg,      sim::SimSegment::kLeftFoot,     sim::SimSegment::kRightUpLeg,
      sim::SimSegment::kRightLeg,     sim::SimSegment::kRightFoot};
  return kMap[humanoid_joint];
}

// The humanoid joint a simulator segment's skin moves with: the clavicles are fixed in the
// simulator's motions and move with the chest.
inline int HumanoidJointOf(int sim_segment) {
  const auto s = sim::SimSegment(sim_segment);
  if (s == sim::SimSegment::kLeftShoulder || s == sim::SimSegment::kRightShoulder) return int(HumanoidJoint::kChest);
  for (int j = 0; j < kHumanoidJointCount; ++j)
    if (SimSegmentOf(j) == s) return j;
  return 0;
}

// Surface points of an occupancy (a second, simple implementation, independent of the carver):
// occupied voxels with an empty face neighbour; the normal is minus the gradient of the 3x3x3
// box-smoothed occupancy; the point lies half a voxel out from the voxel's centre along it.
struct SurfacePoints {
  std::vector<Eigen::Vector3f> points, normals;
};
inline SurfacePoints SurfaceOf(const OccupancyGrid& occ) {
  SurfacePoints out;
  const VoxelGrid& g = occ.grid;
  auto at = [&](int i, int j, int k) -> int { return g.Contains(i, j, k) && occ.occupied[std::size_t(g.Index(i, j, k))]; };
  for (int k = 0; k < g.dims.z(); ++k)
    for (int j = 0; j < g.dims.y(); ++j)
      for (int i = 0; i < g.dims.x(); ++i) {
        if (!at(i, j, k)) continue;
        if (at(i + 1, j, k) && at(i - 1, j, k) && at(i, j + 1, k) && at(i, j - 1, k) && at(i, j, k + 1) && at(i, j, k - 1)) continue;
        Eigen::Vector3d grad = Eigen::Vector3d::Zero();
        for (int dz = -1; dz <= 1; ++dz)
          for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx)
              if (at(i + dx, j + dy, k + dz)) grad += Eigen::Vector3d(dx, dy, dz);
        if (grad.norm() < 1e-9) grad = Eigen::Vector3d(0, 0, -1);
        const Eigen::Vector3d n = -grad.normalized();
        out.points.push_back((g.Centre(i, j, k) + 0.5 * g.voxel_size * n).cast<float>());
        out.normals.push_back(n.cast<float>());
      }
  return out;
}

// A posed performer and its perfect hull (true occupancy) with surface points.
struct TrueScan {
  sim::SimPose pose;
  sim::PoseTruth truth;
  sim::TriangleMesh mesh;
  OccupancyGrid hull;
  SurfacePoints surface;
};

inline TrueScan MakeTrueScan(const sim::Performer& performer, const sim::SimPose& pose, double voxel_size = 0.005,
                             const CaptureVolume& volume = CaptureVolume{}) {
  TrueScan s;
  s.pose = pose;
  s.truth = performer.Truth(pose);
  s.mesh = performer.PosedMesh(pose);
  s.hull.grid = VoxelGrid::Over(volume, voxel_size);
  s.hull.occupied = sim::TrueOccupancy(s.mesh, s.hull.grid);
  s.surface = SurfaceOf(s.hull);
  return s;
}

// Nearest skin vertex lookup on a uniform grid.
class NearestVertex {
 public:
  NearestVertex(const std::vector<Eigen::Vector3f>& v, double cell = 0.02) : v_(v), cell_(cell) {
    for (int i = 0; i < int(v.size()); ++i) grid_[Key(Cell(v[i]))].push_back(i);
  }
  int Find(const Eigen::Vector3f& p) const {
    const Eigen::Vector3i c = Cell(p);
    int best = -1;
    float bd = 1e30f;
    for (int r = 1; r <= 4 && best < 0; ++r)
      for (int dz = -r; dz <= r; ++dz)
        for (int dy = -r; dy <= r; ++dy)
          for (int dx = -r; dx <= r; ++dx) {
            auto it = grid_.find(Key(c + Eigen::Vector3i(dx, dy, dz)));
            if (it == grid_.end()) continue;
            for (int i : it->second) {
              const float d = (v_[i] - p).squaredNorm();
              if (d < bd) bd = d, best = i;
            }
          }
    return best;
  }

 private:
  Eigen::Vector3i Cell(const Eigen::Vector3f& p) const {
    return Eigen::Vector3i(int(std::floor(p.x() / cell_)), int(std::floor(p.y() / cell_)), int(std::floor(p.z() / cell_)));
  }
  static long long Key(const Eigen::Vector3i& c) {
    return (long long)(c.x() + 4096) | ((long long)(c.y() + 4096) << 13) | ((long long)(c.z() + 4096) << 26);
  }
  const std::vector<Eigen::Vector3f>& v_;
  double cell_;
  std::unordered_map<long long, std::vector<int>> grid_;
};

struct TemplateAccuracy {
  std::array<double, kHumanoidJointCount> joint_error{};  // metres
  std::array<double, kHumanoidJointCount> bone_error{};   // metres, |built - true|
  double joint_mean = 0, joint_max = 0, bone_mean = 0, bone_max = 0;
  int worst_joint = 0;
  double segment_correct = 0;  // fraction of surface points on the right segment
  std::array<double, kHumanoidJointCount> segment_correct_per{};  // per true segment
};

inline TemplateAccuracy CompareWithTruth(const BodyTemplate& t, const sim::Performer& performer, const TrueScan& scan) {
  TemplateAccuracy a;
  const KinematicModel& m = t.model;
  for (int j = 0; j < kHumanoidJointCount; ++j) {
    const Eigen::Vector3d truth = scan.truth.joint_position[int(SimSegmentOf(j))];
    a.joint_error[j] = (m.joint(j).origin - truth).norm();
    a.bone_error[j] = std::abs(m.bone_length(j) - performer.BoneLength(SimSegmentOf(j)));
    a.joint_mean += a.joint_error[j] / kHumanoidJointCount;
    a.bone_mean += a.bone_error[j] / kHumanoidJointCount;
    if (a.joint_error[j] > a.joint_max) a.joint_max = a.joint_error[j], a.worst_joint = j;
    a.bone_max = std::max(a.bone_max, a.bone_error[j]);
  }
  const NearestVertex nn(scan.mesh.vertices);
  const std::vector<int>& seg = performer.VertexSegment();
  std::array<int, kHumanoidJointCount> total{}, right{};
  int ok = 0;
  for (int i = 0; i < t.surface.size(); ++i) {
    const int v = nn.Find(t.surface.positions[i]);
    if (v < 0) continue;
    const int truth = HumanoidJointOf(seg[v]);
    ++total[truth];
    if (t.surface.segment[i] == truth) ++ok, ++right[truth];
  }
  a.segment_correct = double(ok) / std::max(1, t.surface.size());
  for (int j = 0; j < kHumanoidJointCount; ++j) a.segment_correct_per[j] = total[j] ? double(right[j]) / total[j] : 1.0;
  return a;
}

}  // namespace hullcap::testing
