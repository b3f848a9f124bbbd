#include "studio_app/app_avatar_export.h"

#include "common/input_error.h"
#include "studio_app/export/avatar_rig.h"
#include "studio_app/export/fbx_writer.h"
#include "studio_app/export/gltf_writer.h"

#include <algorithm>

namespace hullcap::app {

std::string CheckRigOptions(const std::string& rest, const std::string& names, int avatar_triangles) {
  if (!rest.empty() && rest != "tpose" && rest != "apose" && rest != "scan")
    return "rest: '" + rest + "' is not one of tpose, apose, scan";
  const auto& known = exporting::JointNameProfileNames();
  if (std::find(known.begin(), known.end(), names) == known.end()) {
    std::string list;
    for (const std::string& n : known) list += (list.empty() ? "" : ", ") + n;
    return "names: '" + names + "' is not one of the joint-name profiles " + list;
  }
  if (avatar_triangles != 0 && avatar_triangles < 100) return "avatar_triangles must be 0 (keep all) or at least 100";
  return "";
}

exporting::RestPose RestPoseFor(const MotionExportOptions& options, const std::string& format) {
  if (!options.rest.empty()) return exporting::ParseRestPose(options.rest);
  return format == "bvh" ? exporting::RestPose::kScan : exporting::RestPose::kTPose;
}

namespace {
exporting::AvatarRigOptions RigOptions(const MotionExportOptions& options) {
  exporting::AvatarRigOptions ao;
  ao.mesh.target_triangles = options.avatar_triangles;
  return ao;
}
const BodyTemplate& Required(const BodyTemplate* body) {
  if (!body) throw InputError("export: glTF and FBX need the body template for the avatar's surface.");
  return *body;
}
}  // namespace

// glTF and FBX share the default rest pose; an explicit --rest applies to both.
AvatarFiles::AvatarFiles(const exporting::AnimationClip& tracked, const BodyTemplate* body,
                         const MotionExportOptions& options)
    : options_(options),
      rig_options_(RigOptions(options)),
      avatar_(exporting::MakeAvatarRig(tracked, Required(body), RestPoseFor(options, "gltf"), options.names,
                                       rig_options_)) {}

void AvatarFiles::Write(const exporting::AnimationClip& clip,
                        const std::function<std::string(const char*)>& out) const {
  const bool gltf = std::find(options_.formats.begin(), options_.formats.end(), "gltf") != options_.formats.end();
  const bool fbx = std::find(options_.formats.begin(), options_.formats.end(), "fbx") != options_.formats.end();
  // The clip's own rig (same joints, so the same rest pose and the skinned mesh's joint indices).
  const exporting::ExportRig rig =
      exporting::MakeExportRig(clip, RestPoseFor(options_, "gltf"), options_.names, rig_options_.derived);
  if (gltf) {
    exporting::GltfOptions go;
    go.hold_invalid_frames = options_.hold_flagged_frames;
    exporting::WriteGlb(rig.clip, &avatar_.mesh, out("motion.glb"), go);
  }
  if (fbx) {
    exporting::FbxOptions fo;
    fo.hold_invalid_frames = options_.hold_flagged_frames;
    exporting::WriteFbx(rig.clip, &avatar_.mesh, out("motion.fbx"), fo);
  }
}

}  // namespace hullcap::app
