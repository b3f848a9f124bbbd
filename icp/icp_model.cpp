#include "icp/icp_model.h"

#include "rigs/input_error.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

namespace hullcap {

std::string IcpModelOptions::Check() const {
  if (!(sample_spacing > 0 && sample_spacing < 1)) return "'sample_spacing' must be in (0, 1) metres.";
  if (min_samples < 1) return "'min_samples' must be at least 1.";
  return "";
}

std::vector<int> SubsampleBySpacing(const std::vector<Eigen::Vector3f>& points, double spacing) {
  struct Best {
    int index;
    float d2;
  };
  std::unordered_map<std::int64_t, Best> cells;
  cells.reserve(points.size());
  const double inv = 1.0 / spacing;
  for (int i = 0; i < int(points.size()); ++i) {
    const Eigen::Vector3d q = points[i].cast<double>() * inv;
    const std::int64_t x = std::int64_t(std::floor(q.x())), y = std::int64_t(std::floor(q.y())),
                       z = std::int64_t(std::floor(q.z()));
    const std::int64_t key = ((x & 0x1FFFFF) << 42) | ((y & 0x1FFFFF) << 21) | (z & 0x1FFFFF);
    const Eigen::Vector3d c(x + 0.5, y + 0.5, z + 0.5);
    const float d2 = float((q - c).squaredNorm());
    auto it = cells.find(key);
    if (it == cells.end()) {
      cells.emplace(key, Best{i, d2});
    } else if (d2 < it->second.d2) {
      it->second = Best{i, d2};
    }
  }
  std::vector<int> out;
  out.reserve(cells.size());
  for (const auto& kv : cells) out.push_back(kv.second.index);
  std::sort(out.begin(), out.end());
  return out;
}

IcpModel IcpModel::Prepare(const BodyTemplate& body, const IcpModelOptions& options) {
  const std::string opt = options.Check();
  if (!opt.empty()) throw InputError("ICP model options: " + opt);
  const std::string problem = body.Check();
  if (!problem.empty()) throw InputError("body template: " + problem);
  IcpModel m;
  m.options_ = options;
  m.kinematics_ = body.model;
  m.up_ = body.up.normalized();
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
