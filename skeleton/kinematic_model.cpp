#include "skeleton/kinematic_model.h"

#include "common/input_error.h"
#include "skeleton/joint_rotation.h"

#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <set>

namespace hullcap {

namespace {

std::string Where(const std::string& source, const JointDefinition& j, int i) {
  return source + ": joint " + std::to_string(i) + (j.name.empty() ? "" : " '" + j.name + "'");
}

bool IsRotation(const Eigen::Matrix3d& R) {
  if (!R.allFinite()) return false;
  return (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-6 &&
         std::abs(R.determinant() - 1.0) < 1e-6;
}

}  // namespace

KinematicModel KinematicModel::Build(std::vector<JointDefinition> joints, const std::string& source) {
  if (joints.empty()) throw InputError(source + ": the model has no joints.");
  std::set<std::string> names;
  for (int i = 0; i < int(joints.size()); ++i) {
    const JointDefinition& j = joints[i];
    const std::string where = Where(source, j, i);
    if (j.name.empty()) throw InputError(where + ": field 'name' is empty.");
    if (!names.insert(j.name).second) throw InputError(where + ": the name is used by another joint.");
    if (i == 0 && j.parent != -1) throw InputError(where + ": the root (first joint) must have no parent.");
    if (i > 0 && (j.parent < 0 || j.parent >= i))
      throw InputError(where + ": field 'parent' must name a joint listed before it (parent index " +
                       std::to_string(j.parent) + ").");
    if (!j.origin.allFinite()) throw InputError(where + ": field 'origin' is not finite.");
    if (!IsRotation(j.world_from_fixed))
      throw InputError(where + ": field 'world_from_fixed' is not a rotation (orthonormal, determinant +1).");
    if (!ValidJointAxes(j.axes))
      throw InputError(where + ": field 'axes' must be 1 to 3 distinct letters of XYZ, got '" + j.axes + "'.");
    if (i == 0 && j.axes.size() != 3) throw InputError(where + ": the root must rotate about all three axes.");
    for (std::size_t k = 0; k < j.axes.size(); ++k) {
      const JointLimit& l = j.limits[k];
      if (!std::isfinite(l.min) || !std::isfinite(l.max) || l.min > l.max)
        throw InputError(where + ": limit of axis " + std::string(1, j.axes[k]) + " has min > max or is not finite.");
    }
    if (!std::isfinite(j.bone_length) || j.bone_length <= 0)
      throw InputError(where + ": field 'bone_length' must be positive.");
  }
  // Orthonormalise the frames exactly (inputs are rotations to 1e-6).
  for (JointDefinition& j : joints) {
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(j.world_from_fixed, Eigen::ComputeFullU | Eigen::ComputeFullV);
    j.world_from_fixed = svd.matrixU() * svd.matrixV().transpose();
  }

  KinematicModel m;
  const int n = int(joints.size());
  m.joints_ = std::move(joints);
  m.children_.assign(n, {});
  m.depth_.assign(n, 0);
  m.parent_from_fixed_.resize(n);
  m.world_from_fixed_.resize(n);
  for (int i = 0; i < n; ++i) {
    const JointDefinition& j = m.joints_[i];
    Eigen::Isometry3d w = Eigen::Isometry3d::Identity();
    w.linear() = j.world_from_fixed;
    w.translation() = j.origin;
    m.world_from_fixed_[i] = w;
    if (j.parent < 0) {
      m.parent_from_fixed_[i] = w;
    } else {
      m.children_[j.parent].push_back(i);
      m.depth_[i] = m.depth_[j.parent] + 1;
      m.parent_from_fixed_[i] = m.world_from_fixed_[j.parent].inverse(Eigen::Isometry) * w;
    }
  }
  m.breadth_first_.resize(n);
  std::iota(m.breadth_first_.begin(), m.breadth_first_.end(), 0);
  std::stable_sort(m.breadth_first_.begin(), m.breadth_first_.end(),
                   [&](int a, int b) { return m.depth_[a] < m.depth_[b]; });
  return m;
}

int KinematicModel::Find(const std::string& name) const {
  for (int i = 0; i < JointCount(); ++i)
    if (joints_[i].name == name) return i;
  return -1;
}

bool KinematicModel::IsAncestor(int ancestor, int i) const {
  for (int p = joints_[i].parent; p >= 0; p = joints_[p].parent)
    if (p == ancestor) return true;
  return false;
}

}  // namespace hullcap
