#include "studio_app/app_biomech_export.h"

#include "common/input_error.h"
#include "skeleton/body_pose.h"
#include "skeleton/forward_kinematics.h"
#include "studio_app/app_avatar_export.h"
#include "studio_app/export/bvh_writer.h"
#include "studio_app/export/c3d_writer.h"
#include "studio_app/export/export_rig.h"
#include "studio_app/export/marker_set.h"
#include "studio_app/export/motion_filter.h"
#include "studio_app/export/opensim_writer.h"

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <map>

namespace hullcap::app {
namespace fs = std::filesystem;

namespace {
constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

bool Has(const std::vector<std::string>& formats, const char* f) {
  return std::find(formats.begin(), formats.end(), f) != formats.end();
}
}  // namespace

void CheckBiomechanicsOptions(const MotionExportOptions& options, double fps) {
  if (!options.filter) return;
  if (const std::string err = options.filter_options.Check(fps); !err.empty())
    throw InputError("export options: " + err + ".");
}

void WriteBiomechanicsFormats(const KinematicModel& km, const exporting::AnimationClip& clip,
                              const std::vector<exporting::JointAngles>& angles,
                              const std::vector<std::string>& formats, const std::string& dir,
                              const std::string& stem, std::vector<std::string>* files) {
  const bool c3d = Has(formats, "c3d"), trc = Has(formats, "trc"), mot = Has(formats, "mot");
  if (!c3d && !trc && !mot) return;
  const exporting::MarkerSet markers = exporting::StandardMarkerSet(clip);
  auto path = [&](const char* ext) {
    files->push_back((fs::path(dir) / (stem + ext)).string());
    return files->back();
  };
  if (c3d) {
    exporting::C3dOptions co;
    for (int j = 0; j < km.JointCount(); ++j) co.segment_axes.push_back(km.world_from_fixed_neutral(j).linear());
    const exporting::C3dResult r = exporting::WriteC3d(clip, markers, path(".c3d"), co);
    if (!r.note.empty()) std::cerr << "warning: " << files->back() << ": " << r.note << "\n";
  }
  if (trc) exporting::WriteTrc(clip, markers, path(".trc"));
  if (mot) exporting::WriteMot(clip, angles, path(".mot"));
}

std::vector<exporting::JointAngles> ClipJointAngles(const KinematicModel& km, const exporting::AnimationClip& clip) {
  std::vector<exporting::JointAngles> out;
  for (const exporting::ClipFrame& f : clip.frames) {
    if (!f.valid) continue;
    std::vector<Eigen::Matrix3d> world_R(std::size_t(km.JointCount()));
    for (int j = 0; j < km.JointCount(); ++j)
      world_R[std::size_t(j)] = f.world_rotation[std::size_t(j)].toRotationMatrix() * km.world_from_fixed_neutral(j).linear();
    const BodyPose pose = PoseFromWorldRotations(km, f.root_position, world_R);
    for (int j = 0; j < km.JointCount(); ++j) {
      exporting::JointAngles a;
      a.frame = f.frame;
      a.joint = km.name(j);
      a.axes = km.axes(j);
      for (int k = 0; k < km.DofCount(j); ++k) a.degrees.push_back(pose.angles[std::size_t(j)][k] * kRadToDeg);
      a.rotation = MotionQuaternion(km, pose, j);
      out.push_back(a);
    }
  }
  return out;
}

std::string ExportFilteredMotion(const KinematicModel& km, const exporting::AnimationClip& clip,
                                 const std::vector<exporting::FrameFit>& fits, const MotionExportOptions& o,
                                 const AvatarFiles* avatar, const std::string& dir, std::vector<std::string>* files) {
  const exporting::MotionFilterResult filtered = exporting::FilterClip(clip, o.filter_options);
  const exporting::AnimationClip& fc = filtered.clip;
  const std::vector<exporting::JointAngles> angles = ClipJointAngles(km, fc);
  auto path = [&](const char* name) {
    files->push_back((fs::path(dir) / name).string());
    return files->back();
  };
  if (Has(o.formats, "bvh")) {
    exporting::BvhOptions bo;
    bo.hold_invalid_frames = o.hold_flagged_frames;
    bo.decimals = o.bvh_decimals;
    const exporting::ExportRig rig = exporting::MakeExportRig(fc, RestPoseFor(o, "bvh"), o.names);
    exporting::WriteBvh(rig.clip, path("motion_filtered.bvh"), bo);
  }
  WriteBiomechanicsFormats(km, fc, angles, o.formats, dir, "motion_filtered", files);
  if (Has(o.formats, "csv")) {
    exporting::WriteJointCentresCsv(fc, path("joint_centres_filtered.csv"));
    exporting::WriteJointAnglesCsv(angles, path("joint_angles_filtered.csv"));
  }
  if (Has(o.formats, "json")) {
    // A bridged frame says so: its pose is interpolated, not fitted.
    std::map<int, std::string> bridged;
    for (const exporting::ClipFrame& f : fc.frames)
      if (f.status.rfind("bridged", 0) == 0) bridged[f.frame] = f.status;
    std::vector<exporting::FrameFit> rows = fits;
    for (exporting::FrameFit& r : rows)
      if (const auto it = bridged.find(r.frame); it != bridged.end()) r.reason = it->second;
    exporting::WriteMotionJson(fc, angles, rows, path("motion_filtered.json"));
  }
  if (avatar) {
    // The avatar writer names motion.glb / motion.fbx: the filtered copies go beside them.
    avatar->Write(fc, [&](const char* name) {
      std::string n = name;
      if (n.rfind("motion.", 0) == 0) n = "motion_filtered." + n.substr(7);
      return path(n.c_str());
    });
  }
  return filtered.Summary();
}

}  // namespace hullcap::app
