#include "studio_app/export/derived_joints.h"

#include "common/input_error.h"

namespace hullcap::exporting {

std::string DerivedJointsOptions::Check() const {
  if (!(clavicle_fraction > 0 && clavicle_fraction < 1)) return "clavicle_fraction must be between 0 and 1";
  if (!(toe_fraction > 0 && toe_fraction < 1)) return "toe_fraction must be between 0 and 1";
  return "";
}

DerivedJointsResult AddClaviclesAndToes(const AnimationClip& clip, const DerivedJointsOptions& options) {
  if (const std::string err = options.Check(); !err.empty()) throw InputError("derived joints: " + err);
  if (const std::string err = clip.Check(); !err.empty()) throw InputError("derived joints: " + err);
  const int neck = clip.Find("Neck"), chest = clip.Find("Chest");
  DerivedJointsResult res;
  AnimationClip& out = res.clip;
  out.fps = clip.fps;
  out.forward = clip.forward;
  out.up = clip.up;
  std::vector<int> new_index(clip.joints.size(), -1);
  // Per new joint: the input joint whose rotation it takes (itself, or the parent it is fixed in).
  std::vector<int> rotation_of;
  auto add = [&](ClipJoint j, int source, int rotation_source) {
    out.joints.push_back(std::move(j));
    res.source_index.push_back(source);
    rotation_of.push_back(rotation_source);
    return int(out.joints.size()) - 1;
  };
  for (std::size_t i = 0; i < clip.joints.size(); ++i) {
    ClipJoint j = clip.joints[i];
    const int old_parent = j.parent;
    j.parent = old_parent < 0 ? -1 : new_index[std::size_t(old_parent)];
    const bool left = j.name == "LeftArm", right = j.name == "RightArm";
    if ((left || right) && neck >= 0 && old_parent == chest && chest >= 0) {
      const std::string name = left ? "LeftShoulder" : "RightShoulder";
      if (clip.Find(name) < 0) {
        ClipJoint c;
        c.name = name;
        c.parent = j.parent;
        const Eigen::Vector3d base = clip.joints[std::size_t(neck)].rest_position;
        c.rest_position = base + options.clavicle_fraction * (j.rest_position - base);
        j.parent = add(c, -1, chest);
        res.derived.push_back(name);
      }
    }
    new_index[i] = add(j, int(i), int(i));
    const bool lf = j.name == "LeftFoot", rf = j.name == "RightFoot";
    if (lf || rf) {
      const std::string name = lf ? "LeftToeBase" : "RightToeBase";
      bool has_child = false;
      for (std::size_t k = i + 1; k < clip.joints.size(); ++k) has_child |= clip.joints[k].parent == int(i);
      if (clip.Find(name) < 0 && !has_child) {
        ClipJoint t;
        t.name = name;
        t.parent = new_index[i];
        t.rest_position = j.rest_position + options.toe_fraction * (j.rest_end - j.rest_position);
        t.rest_end = j.rest_end;
        add(t, -1, int(i));
        res.derived.push_back(name);
      }
    }
  }
  for (const ClipFrame& f : clip.frames) {
    ClipFrame g = f;
    g.world_rotation.clear();
    for (int src : rotation_of) g.world_rotation.push_back(f.world_rotation[std::size_t(src)]);
    out.frames.push_back(std::move(g));
  }
  return res;
}

std::vector<int> LabelsWithDerivedJoints(const DerivedJointsResult& derived, const std::vector<Eigen::Vector3f>& vertices,
                                         const std::vector<int>& input_labels) {
  const AnimationClip& clip = derived.clip;
  std::vector<int> to_new(derived.source_index.size(), -1);
  for (std::size_t j = 0; j < derived.source_index.size(); ++j)
    if (derived.source_index[j] >= 0) to_new[std::size_t(derived.source_index[j])] = int(j);
  std::vector<int> out;
  for (int l : input_labels) {
    if (l < 0 || l >= int(to_new.size()) || to_new[std::size_t(l)] < 0)
      throw InputError("derived joints: the label " + std::to_string(l) + " is not a joint of the tracked clip.");
    out.push_back(to_new[std::size_t(l)]);
  }
  const Eigen::Vector3d up = clip.up.normalized();
  for (std::size_t c = 0; c < clip.joints.size(); ++c) {
    if (derived.source_index[c] >= 0) continue;
    const int p = clip.joints[c].parent;
    const Eigen::Vector3d x = clip.joints[c].rest_position;
    const Eigen::Vector3d bone = clip.RestBoneVector(int(c));
    const Eigen::Vector3d a = bone.normalized();
    const std::vector<int> kids = clip.Children(int(c));
    for (std::size_t i = 0; i < vertices.size(); ++i) {
      if (out[i] != p) continue;
      const Eigen::Vector3d v = vertices[i].cast<double>();
      if ((v - x).dot(a) <= 0) continue;
      if (!kids.empty() && (v - clip.joints[std::size_t(kids[0])].rest_position).dot(up) < -0.5 * bone.norm()) continue;
      out[i] = int(c);
    }
  }
  return out;
}

}  // namespace hullcap::exporting
