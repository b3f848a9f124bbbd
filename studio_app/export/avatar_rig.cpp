#include "studio_app/export/avatar_rig.h"

#include "common/input_error.h"

#include <cstdio>

namespace hullcap::exporting {

std::string AvatarRigOptions::Check() const {
  if (std::string e = mesh.Check(); !e.empty()) return "mesh." + e;
  if (std::string e = skin.Check(); !e.empty()) return "skin." + e;
  if (std::string e = derived.Check(); !e.empty()) return "derived." + e;
  return "";
}

std::string AvatarRig::Summary() const {
  char b[128];
  std::snprintf(b, sizeof b, "; %zu vertices, %d blended across joints", mesh.vertices.size(), blended_vertices);
  return surface.Summary() + b;
}

AvatarRig MakeAvatarRig(const AnimationClip& tracked, const BodyTemplate& body, RestPose rest,
                        const std::string& names_profile, const AvatarRigOptions& options) {
  if (const std::string err = options.Check(); !err.empty()) throw InputError("avatar: " + err);
  AvatarRig a;
  a.rig = MakeExportRig(tracked, rest, names_profile, options.derived);
  a.surface = BuildAvatarMesh(body, options.mesh);
  std::vector<int> to_clip(std::size_t(body.model.JointCount()), -1);
  for (int j = 0; j < body.model.JointCount(); ++j) {
    to_clip[std::size_t(j)] = tracked.Find(body.model.name(j));
    if (to_clip[std::size_t(j)] < 0)
      throw InputError("avatar: the template's joint " + body.model.name(j) + " is not in the exported motion.");
  }
  std::vector<int> labels;
  for (int s : a.surface.segment) labels.push_back(to_clip[std::size_t(s)]);
  labels = LabelsWithDerivedJoints(a.rig.derived, a.surface.vertices, labels);
  SkinWeightResult w = ComputeSkinWeights(a.rig.derived.clip, a.surface.vertices, a.surface.triangles, labels, options.skin);
  a.blended_vertices = w.blended_vertices;
  a.mesh = PoseSkinnedMesh(w.mesh, a.rig.rest.new_from_old);
  return a;
}

}  // namespace hullcap::exporting
