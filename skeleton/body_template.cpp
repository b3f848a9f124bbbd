#include "skeleton/body_template.h"

#include <cmath>

namespace hullcap {

std::vector<int> BodyTemplate::PointsPerSegment() const {
  std::vector<int> n(model.JointCount(), 0);
  for (int s : surface.segment)
    if (s >= 0 && s < int(n.size())) ++n[s];
  return n;
}

std::string BodyTemplate::Check() const {
  const int joints = model.JointCount();
  if (joints == 0) return "the template has no skeleton (no joints).";
  const int n = surface.size();
  if (n == 0) return "the template has no surface points.";
  if (int(surface.normals.size()) != n) return "surface 'normals' has a different count than 'positions'.";
  if (int(surface.segment.size()) != n) return "surface 'segments' has a different count than 'positions'.";
  for (int i = 0; i < n; ++i) {
    if (!surface.positions[i].allFinite()) return "surface point " + std::to_string(i) + " is not finite.";
    if (std::abs(surface.normals[i].norm() - 1.0f) > 1e-3f)
      return "surface normal " + std::to_string(i) + " is not a unit vector.";
    if (surface.segment[i] < 0 || surface.segment[i] >= joints)
      return "surface point " + std::to_string(i) + " belongs to segment " + std::to_string(surface.segment[i]) +
             ", which is not a joint.";
  }
  const std::vector<int> per = PointsPerSegment();
  for (int j = 0; j < joints; ++j)
    if (per[j] == 0) return "segment '" + model.name(j) + "' has no surface points.";
  const int nv = int(mesh.vertices.size());
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k)
      if (mesh.triangles[t][k] < 0 || mesh.triangles[t][k] >= nv)
        return "mesh triangle " + std::to_string(t) + " has a vertex index out of range.";
  if (!mesh.vertex_segment.empty() && int(mesh.vertex_segment.size()) != nv)
    return "mesh 'vertex_segments' has a different count than 'vertices'.";
  for (int s : mesh.vertex_segment)
    if (s < 0 || s >= joints) return "mesh vertex segment " + std::to_string(s) + " is not a joint.";
  if (!forward.allFinite() || !up.allFinite()) return "'forward' or 'up' is not finite.";
  return "";
}

}  // namespace hullcap
