#include "icp/icp_model.h"

#include "common/input_error.h"
#include "skeleton/forward_kinematics.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>

namespace hullcap {

std::string IcpModelOptions::Check() const {
  if (!(sample_spacing > 0 && sample_spacing < 1)) return "'sample_spacing' must be in (0, 1) metres.";
  if (min_samples < 1) return "'min_samples' must be at least 1.";
  if (!(pairing_spacing >= 0 && pairing_spacing < 1)) return "'pairing_spacing' must be in [0, 1) metres.";
  return "";
}

std::vector<int> SubsampleBySpacing(const std::vector<Eigen::Vector3f>& points, double spacing) {
  struct Best {
    int index;
    float d2;
  };
  const double inv = 1.0 / spacing;
  // Cell coordinates of every point (and its squared distance to the cell's centre, in cells).
  std::vector<Eigen::Matrix<std::int64_t, 3, 1>> cell(points.size());
  std::vector<float> d2(points.size());
  Eigen::Matrix<std::int64_t, 3, 1> lo = Eigen::Matrix<std::int64_t, 3, 1>::Constant(INT64_MAX);
  Eigen::Matrix<std::int64_t, 3, 1> hi = Eigen::Matrix<std::int64_t, 3, 1>::Constant(INT64_MIN);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d q = points[i].cast<double>() * inv;
    cell[i] = {std::int64_t(std::floor(q.x())), std::int64_t(std::floor(q.y())), std::int64_t(std::floor(q.z()))};
    const Eigen::Vector3d c(cell[i].x() + 0.5, cell[i].y() + 0.5, cell[i].z() + 0.5);
    d2[i] = float((q - c).squaredNorm());
    lo = lo.cwiseMin(cell[i]);
    hi = hi.cwiseMax(cell[i]);
  }
  std::vector<int> out;
  if (points.empty()) return out;
  // One slot per cell of the bounding box when that is compact (a body's hull is), else a hash map.
  const Eigen::Matrix<std::int64_t, 3, 1> dim = hi - lo + Eigen::Matrix<std::int64_t, 3, 1>::Ones();
  const double cells = double(dim.x()) * double(dim.y()) * double(dim.z());
  if (cells <= 16.0 * double(points.size()) + (1 << 20)) {
    std::vector<int> best(std::size_t(cells), -1);
    for (int i = 0; i < int(points.size()); ++i) {
      const Eigen::Matrix<std::int64_t, 3, 1> c = cell[i] - lo;
      int& b = best[std::size_t((c.z() * dim.y() + c.y()) * dim.x() + c.x())];
      if (b < 0 || d2[i] < d2[b]) b = i;
    }
    for (int b : best)
      if (b >= 0) out.push_back(b);
  } else {
    std::unordered_map<std::int64_t, Best> map;
    map.reserve(points.size());
    for (int i = 0; i < int(points.size()); ++i) {
      const std::int64_t key =
          ((cell[i].x() & 0x1FFFFF) << 42) | ((cell[i].y() & 0x1FFFFF) << 21) | (cell[i].z() & 0x1FFFFF);
      auto it = map.find(key);
      if (it == map.end()) {
        map.emplace(key, Best{i, d2[i]});
      } else if (d2[i] < it->second.d2) {
        it->second = Best{i, d2[i]};
      }
    }
    for (const auto& kv : map) out.push_back(kv.second.index);
  }
  std::sort(out.begin(), out.end());
  return out;
}

namespace {

// A tree over the points at `indices` (its indices are positions in `indices`).
PointTree TreeOf(const std::vector<Eigen::Vector3f>& points, const std::vector<int>& indices) {
  std::vector<Eigen::Vector3f> subset;
  subset.reserve(indices.size());
  for (int k : indices) subset.push_back(points[k]);
  return PointTree(subset);
}

}  // namespace

double StraightHingeAngle(const KinematicModel& model, int j) {
  if (model.parent(j) < 0 || model.DofCount(j) != 1) return 0.0;
  const char axis = model.axes(j)[0];
  if (axis != 'X' && axis != 'Y') return 0.0;
  const Eigen::Vector3d a = axis == 'X' ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  // The parent's bone (its fixed Z, which is its moving Z in the neutral pose) in j's fixed frame.
  const Eigen::Vector3d d = model.parent_from_fixed(j).linear().transpose() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  return std::atan2(a.dot(z.cross(d)), z.dot(d));
}

KinematicModel WithHingeLimitsFromStraight(const KinematicModel& model) {
  std::vector<JointDefinition> joints(model.JointCount());
  for (int j = 0; j < model.JointCount(); ++j) {
    JointDefinition& d = joints[j];
    d = model.joint(j);
    d.origin = model.world_from_fixed_neutral(j).translation();
    d.world_from_fixed = model.world_from_fixed_neutral(j).linear();
    const double straight = StraightHingeAngle(model, j);
    if (straight != 0.0) {
      d.limits[0].min += straight;
      d.limits[0].max += straight;
    }
  }
  return KinematicModel::Build(std::move(joints), "template with hinge limits from the straight limb");
}

IcpModel IcpModel::Prepare(const BodyTemplate& body, const IcpModelOptions& options) {
  const std::string opt = options.Check();
  if (!opt.empty()) throw InputError("ICP model options: " + opt);
  const std::string problem = body.Check();
  if (!problem.empty()) throw InputError("body template: " + problem);
  IcpModel m;
  m.options_ = options;
  m.kinematics_ = options.hinge_limits_from_straight ? WithHingeLimitsFromStraight(body.model) : body.model;
  m.up_ = body.up.normalized();
  m.neutral_world_ = ForwardKinematics(m.kinematics_, NeutralPose(m.kinematics_));
  m.coarse_rotations_.resize(m.kinematics_.JointCount());
  for (int j = 0; j < m.kinematics_.JointCount(); ++j)
    m.coarse_rotations_[j] = CoarseRotations(m.kinematics_, j, m.coarse_spec_);
  const int n = body.model.JointCount();
  m.segments_.resize(n);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int k = 0; k < body.surface.size(); ++k) {
    const int s = body.surface.segment[k];
    const Eigen::Isometry3d fixed_from_world = body.model.world_from_fixed_neutral(s).inverse(Eigen::Isometry);
    const Eigen::Vector3d p = body.surface.positions[k].cast<double>();
    m.segments_[s].points.push_back((fixed_from_world * p).cast<float>());
    m.segments_[s].normals.push_back((fixed_from_world.linear() * body.surface.normals[k].cast<double>()).cast<float>());
    sum += p;
  }
  m.neutral_centroid_ = sum / std::max(1, body.surface.size());
  for (SegmentSurface& s : m.segments_) {
    // Subsample; if too coarse for a small segment, refine the spacing until enough samples exist.
    double spacing = options.sample_spacing;
    s.samples = SubsampleBySpacing(s.points, spacing);
    while (int(s.samples.size()) < std::min(options.min_samples, int(s.points.size())) && spacing > 1e-4) {
      spacing *= 0.7;
      s.samples = SubsampleBySpacing(s.points, spacing);
    }
    s.tree = PointTree(s.points);
    s.sample_tree = TreeOf(s.points, s.samples);
    if (options.pairing_spacing > 0) {
      s.pairing = SubsampleBySpacing(s.points, options.pairing_spacing);
    } else {
      s.pairing.resize(s.points.size());
      for (std::size_t k = 0; k < s.points.size(); ++k) s.pairing[k] = int(k);
    }
    s.pairing_tree = TreeOf(s.points, s.pairing);
    Eigen::Vector3f lo = s.points[0], hi = s.points[0];
    for (const Eigen::Vector3f& p : s.points) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    s.centre = 0.5f * (lo + hi);
    float r2 = 0;
    for (const Eigen::Vector3f& p : s.points) r2 = std::max(r2, (p - s.centre).squaredNorm());
    s.radius = std::sqrt(r2);
  }
  return m;
}

int IcpModel::SampleCount() const {
  int n = 0;
  for (const SegmentSurface& s : segments_) n += int(s.samples.size());
  return n;
}

}  // namespace hullcap
