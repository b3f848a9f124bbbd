#include "studio_app/export/skin_weights.h"

#include "common/input_error.h"

#include <algorithm>
#include <cmath>
#include <map>

namespace hullcap::exporting {

std::string SkinnedMesh::Check(int joint_count) const {
  if (joints.size() != vertices.size() || weights.size() != vertices.size())
    return "the skin has " + std::to_string(joints.size()) + " joint and " + std::to_string(weights.size()) +
           " weight entries for " + std::to_string(vertices.size()) + " vertices";
  for (std::size_t t = 0; t < triangles.size(); ++t)
    for (int k = 0; k < 3; ++k)
      if (triangles[t][k] < 0 || triangles[t][k] >= int(vertices.size()))
        return "triangle " + std::to_string(t) + " has a vertex index out of range";
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    double sum = 0;
    for (int k = 0; k < kMaxInfluences; ++k) {
      if (joints[i][k] < 0 || joints[i][k] >= joint_count)
        return "vertex " + std::to_string(i) + " is bound to joint " + std::to_string(joints[i][k]) + ", not a joint";
      if (!(weights[i][k] >= 0)) return "vertex " + std::to_string(i) + " has a negative weight";
      sum += weights[i][k];
    }
    if (std::abs(sum - 1.0) > 1e-5) return "the weights of vertex " + std::to_string(i) + " sum to " + std::to_string(sum);
  }
  return "";
}

std::string SkinWeightOptions::Check() const {
  if (!(band_fraction > 0 && band_fraction <= 1)) return "band_fraction must be in (0, 1]";
  if (!(max_band_m > 0)) return "max_band_m must be positive";
  if (!(radius_scale > 0)) return "radius_scale must be positive";
  return "";
}

namespace {

double Smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3 - 2 * x);
}

struct Boundary {
  int parent = -1, child = -1;  // segments meeting at the joint (child = the joint itself)
  Eigen::Vector3d centre, axis;
  double band = 0, radius = 0;
};

}  // namespace

SkinWeightResult ComputeSkinWeights(const AnimationClip& clip, const std::vector<Eigen::Vector3f>& vertices,
                                    const std::vector<Eigen::Vector3i>& triangles, const std::vector<int>& label,
                                    const SkinWeightOptions& options) {
  if (const std::string err = options.Check(); !err.empty()) throw InputError("skin weights: " + err);
  if (label.size() != vertices.size())
    throw InputError("skin weights: " + std::to_string(label.size()) + " labels for " + std::to_string(vertices.size()) +
                     " vertices.");
  const int n = int(clip.joints.size());
  for (std::size_t i = 0; i < label.size(); ++i)
    if (label[i] < 0 || label[i] >= n)
      throw InputError("skin weights: vertex " + std::to_string(i) + " is labelled " + std::to_string(label[i]) +
                       ", not a joint of the clip.");
  // One boundary per non-root joint.
  std::vector<Boundary> bounds(static_cast<std::size_t>(n));
  for (int j = 1; j < n; ++j) {
    Boundary& b = bounds[std::size_t(j)];
    b.parent = clip.joints[std::size_t(j)].parent;
    b.child = j;
    b.centre = clip.joints[std::size_t(j)].rest_position;
    const Eigen::Vector3d bone = clip.RestBoneVector(j);
    b.axis = bone.norm() > 1e-9 ? bone.normalized() : Eigen::Vector3d::UnitZ();
    const double shorter = std::min(bone.norm(), clip.RestBoneVector(b.parent).norm());
    b.band = std::max(1e-3, std::min(options.max_band_m, options.band_fraction * shorter));
    std::vector<double> d;
    for (std::size_t i = 0; i < vertices.size(); ++i)
      if (label[i] == j) {
        const Eigen::Vector3d v = vertices[i].cast<double>() - b.centre;
        if (std::abs(v.dot(b.axis)) < b.band) d.push_back(v.norm());
      }
    if (!d.empty()) {
      std::nth_element(d.begin(), d.begin() + long(d.size() / 2), d.end());
      b.radius = options.radius_scale * d[d.size() / 2];
    }
  }
  std::vector<std::vector<int>> children(static_cast<std::size_t>(n));
  for (int j = 1; j < n; ++j) children[std::size_t(clip.joints[std::size_t(j)].parent)].push_back(j);

  SkinWeightResult res;
  SkinnedMesh& m = res.mesh;
  m.vertices = vertices;
  m.triangles = triangles;
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    const int s = label[i];
    const Eigen::Vector3d v = vertices[i].cast<double>();
    std::map<int, double> w;
    double keep = 1.0;  // share the label keeps
    auto blend = [&](const Boundary& b, bool label_is_child) {
      if (b.radius <= 0) return;
      const Eigen::Vector3d r = v - b.centre;
      const double t = r.dot(b.axis);
      if (std::abs(t) >= b.band) return;
      const double rho = std::clamp(1.0 - (r.norm() - b.radius) / (0.5 * b.radius), 0.0, 1.0);
      if (rho <= 0) return;
      const double child_share = Smoothstep((t + b.band) / (2 * b.band));
      const double other = rho * (label_is_child ? 1.0 - child_share : child_share);
      w[label_is_child ? b.parent : b.child] += other;
      keep *= 1.0 - other;
    };
    if (s > 0) blend(bounds[std::size_t(s)], true);
    for (int c : children[std::size_t(s)]) blend(bounds[std::size_t(c)], false);
    w[s] += keep;
    std::vector<std::pair<double, int>> ranked;
    for (const auto& [j, x] : w)
      if (x > 1e-6) ranked.emplace_back(x, j);
    std::sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
    if (ranked.size() > std::size_t(kMaxInfluences)) ranked.resize(kMaxInfluences);
    double sum = 0;
    for (const auto& r : ranked) sum += r.first;
    std::array<int, kMaxInfluences> js{};
    std::array<float, kMaxInfluences> ws{};
    for (std::size_t k = 0; k < ranked.size(); ++k) {
      js[k] = ranked[k].second;
      ws[k] = float(ranked[k].first / sum);
    }
    // Exactly 1 in float: the largest weight takes the rounding.
    float fsum = 0;
    for (std::size_t k = 1; k < ranked.size(); ++k) fsum += ws[k];
    ws[0] = 1.0f - fsum;
    m.joints.push_back(js);
    m.weights.push_back(ws);
    res.max_influences = std::max(res.max_influences, int(ranked.size()));
    if (ranked.size() > 1) ++res.blended_vertices;
  }
  return res;
}

SkinnedMesh PoseSkinnedMesh(const SkinnedMesh& mesh, const std::vector<Eigen::Isometry3d>& new_from_old) {
  SkinnedMesh out = mesh;
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    const Eigen::Vector3d v = mesh.vertices[i].cast<double>();
    for (int k = 0; k < kMaxInfluences; ++k)
      if (mesh.weights[i][k] > 0) p += double(mesh.weights[i][k]) * (new_from_old[std::size_t(mesh.joints[i][k])] * v);
    out.vertices[i] = p.cast<float>();
  }
  return out;
}

}  // namespace hullcap::exporting
