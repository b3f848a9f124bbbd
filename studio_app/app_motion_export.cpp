#include "studio_app/app_motion_export.h"

#include "common/atomic_file.h"
#include "common/input_error.h"
#include "session/session.h"
#include "skeleton/body_pose.h"
#include "studio_app/app_avatar_export.h"
#include "studio_app/app_biomech_export.h"
#include "studio_app/app_tracked_session.h"
#include "studio_app/export/bvh_writer.h"
#include "studio_app/export/export_rig.h"
#include "studio_app/export/motion_tables.h"
#include "studio_app/export/tracked_clip.h"

#include <nlohmann/json.hpp>

#include <memory>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>

namespace hullcap::app {
namespace fs = std::filesystem;

namespace {
constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

bool Wants(const MotionExportOptions& o, const char* format) {
  return std::find(o.formats.begin(), o.formats.end(), format) != o.formats.end();
}
}  // namespace

const std::vector<std::string>& MotionExportFormats() {
  static const std::vector<std::string> kFormats = {"bvh", "c3d", "trc", "mot", "csv", "json", "gltf", "fbx"};
  return kFormats;
}

std::string MotionExportOptions::Check() const {
  const std::vector<std::string>& known = MotionExportFormats();
  std::string list;
  for (const std::string& f : known) list += (list.empty() ? "" : ", ") + f;
  if (formats.empty()) return "formats: name at least one of " + list;
  for (const std::string& f : formats)
    if (std::find(known.begin(), known.end(), f) == known.end()) return "formats: '" + f + "' is not one of " + list;
  if (bvh_decimals < 1 || bvh_decimals > 9) return "bvh_decimals must be between 1 and 9";
  if (std::string e = CheckRigOptions(rest, names, avatar_triangles); !e.empty()) return e;
  return "";
}

std::string MotionExportOptionsToJson(const MotionExportOptions& o) {
  nlohmann::ordered_json j;
  j["format"] = "hullcap-export-options/1";
  j["tracking_dir"] = o.tracking_dir;
  j["template"] = o.template_path;
  j["out_dir"] = o.out_dir;
  j["formats"] = o.formats;
  j["hold_flagged_frames"] = o.hold_flagged_frames;
  j["export_poor"] = o.export_poor;
  j["bvh_decimals"] = o.bvh_decimals;
  j["filter"] = o.filter;
  j["filter_cutoff_hz"] = o.filter_options.cutoff_hz;
  j["filter_order"] = o.filter_options.order;
  j["filter_gaps"] = exporting::ToString(o.filter_options.gaps);
  j["filter_max_bridge_seconds"] = o.filter_options.max_bridge_seconds;
  j["filter_spike_deg"] = o.filter_options.spike_deg;
  j["filter_spike_m"] = o.filter_options.spike_m;
  j["filter_poor"] = o.filter_options.filter_poor;
  j["rest"] = o.rest;
  j["names"] = o.names;
  j["avatar_triangles"] = o.avatar_triangles;
  return j.dump(2) + "\n";
}

std::string MotionExportResult::Summary() const {
  char b[256];
  std::snprintf(b, sizeof b, "exported %d frames (%d with their own pose, %d flagged) into %s in %.2f s", frames,
                valid, flagged, out_dir.c_str(), seconds);
  std::string s = b;
  for (const std::string& l : flagged_lines) s += "\n  " + l;
  if (!avatar.empty()) s += "\n  " + avatar;
  if (flagged > int(flagged_lines.size()))
    s += "\n  ... and " + std::to_string(flagged - int(flagged_lines.size())) + " more (see fit.csv)";
  if (!filter_summary.empty()) s += "\n" + filter_summary;
  for (const std::string& f : files) s += "\n  " + f;
  return s;
}

MotionExportResult ExportTrackedFrames(const KinematicModel& km, const std::vector<TrackedFrame>& tracked,
                                       int first_frame, int frame_count, double fps, const std::string& out_dir,
                                       const MotionExportOptions& options, const BodyTemplate* body) {
  if (const std::string err = options.Check(); !err.empty()) throw InputError("export options: " + err);
  if (frame_count <= 0) throw InputError("export: there are no frames to export.");
  if (!(fps > 0)) throw InputError("export: the session's frame rate must be positive.");
  CheckBiomechanicsOptions(options, fps);
  if ((Wants(options, "gltf") || Wants(options, "fbx")) && !body)
    throw InputError("export: glTF and FBX need the body template for the avatar's surface.");
  const auto t0 = std::chrono::steady_clock::now();
  std::map<int, const TrackedFrame*> by_frame;
  for (const TrackedFrame& t : tracked) by_frame[t.frame] = &t;

  exporting::AnimationClip clip = exporting::TrackedClipSkeleton(km, fps);
  MotionExportResult res;
  res.out_dir = out_dir;
  std::vector<exporting::JointAngles> angles;
  std::vector<exporting::FrameFit> fit_rows;
  for (int frame = first_frame; frame < first_frame + frame_count; ++frame) {
    auto it = by_frame.find(frame);
    const TrackedFrame* t = it == by_frame.end() ? nullptr : it->second;
    std::string why;
    if (!t) {
      why = "not tracked (no pose file)";
    } else if (t->fit.status == FitStatus::kFailed) {
      why = "fit failed: " + t->fit.reason;
    } else if (t->fit.status == FitStatus::kPoor && !options.export_poor) {
      why = "poor fit: " + t->fit.reason;
    } else if (int(t->fit.world_from_joint.size()) != km.JointCount()) {
      why = "the pose file holds no pose";
    }
    exporting::ClipFrame cf;
    cf.frame = frame;
    if (why.empty()) cf = exporting::TrackedClipFrame(km, frame, t->fit.world_from_joint);
    cf.valid = why.empty();
    cf.status = !cf.valid ? why : t->fit.status == FitStatus::kOk ? "ok" : "poor: " + t->fit.reason;
    if (cf.valid) {
      ++res.valid;
      const FrameFit& f = t->fit;
      for (int j = 0; j < km.JointCount(); ++j) {
        exporting::JointAngles a;
        a.frame = frame;
        a.joint = km.name(j);
        a.axes = km.axes(j);
        for (int k = 0; k < km.DofCount(j); ++k) a.degrees.push_back(f.pose.angles[std::size_t(j)][k] * kRadToDeg);
        a.rotation = MotionQuaternion(km, f.pose, j);
        angles.push_back(a);
      }
    } else {
      ++res.flagged;
      if (res.flagged_lines.size() < 20) res.flagged_lines.push_back("frame " + std::to_string(frame) + ": " + why);
      cf.root_position = km.world_from_fixed_neutral(0).translation();
      cf.world_rotation.assign(std::size_t(km.JointCount()), Eigen::Quaterniond::Identity());
    }
    clip.frames.push_back(cf);
    exporting::FrameFit row;
    row.frame = frame;
    row.ok = t && t->fit.status == FitStatus::kOk;
    row.reason = row.ok ? "" : (t && cf.valid ? cf.status : why);
    row.residual_m = t ? t->fit.residual_rms : 0.0;
    row.inlier_ratio = t ? t->fit.inlier_ratio : 0.0;
    fit_rows.push_back(row);
  }
  res.frames = frame_count;

  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) throw InputError("export: cannot create the folder " + out_dir + " (" + ec.message() + ").");
  const fs::path dir = fs::absolute(out_dir);
  auto out = [&](const char* name) {
    res.files.push_back((dir / name).string());
    return res.files.back();
  };
  if (Wants(options, "bvh")) {
    exporting::BvhOptions bo;
    bo.hold_invalid_frames = options.hold_flagged_frames;
    bo.decimals = options.bvh_decimals;
    const exporting::ExportRig rig = exporting::MakeExportRig(clip, RestPoseFor(options, "bvh"), options.names);
    exporting::WriteBvh(rig.clip, out("motion.bvh"), bo);
  }
  if (Wants(options, "csv")) {
    exporting::WriteJointCentresCsv(clip, out("joint_centres.csv"));
    exporting::WriteJointAnglesCsv(angles, out("joint_angles.csv"));
    exporting::WriteFrameFitCsv(fit_rows, out("fit.csv"));
  }
  if (Wants(options, "json")) exporting::WriteMotionJson(clip, angles, fit_rows, out("motion.json"));
  std::unique_ptr<AvatarFiles> avatar;
  if (Wants(options, "gltf") || Wants(options, "fbx")) {
    avatar = std::make_unique<AvatarFiles>(clip, body, options);
    avatar->Write(clip, out);
    res.avatar = avatar->Summary();
  }
  WriteBiomechanicsFormats(km, clip, angles, options.formats, dir.string(), "motion", &res.files);  // c3d, trc, mot
  if (options.filter)
    res.filter_summary = ExportFilteredMotion(km, clip, fit_rows, options, avatar.get(), dir.string(), &res.files);
  WriteFileAtomically(out("export_options.json"), MotionExportOptionsToJson(options));
  RemoveLeftoverTemporaries(dir.string());  // of an earlier export that was killed while writing
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

MotionExportResult ExportMotion(const std::string& session_dir, const MotionExportOptions& options) {
  if (const std::string err = options.Check(); !err.empty()) throw InputError("export options: " + err);
  const Session session = Session::Open(session_dir);
  const TrackedSession t = LoadTrackedSession(session, options.tracking_dir, options.template_path, "export");
  MotionExportOptions used = options;
  used.template_path = t.template_path;
  used.tracking_dir = t.tracking_dir;
  used.out_dir = options.out_dir.empty() ? (fs::path(session_dir) / "export").string() : options.out_dir;
  return ExportTrackedFrames(t.body.model, t.frames, session.first_frame(), session.info().frame_count,
                             session.info().fps, used.out_dir, used, &t.body);
}

}  // namespace hullcap::app
