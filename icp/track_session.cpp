#include "icp/track_session.h"

#include "icp/track_stage.h"

#include "carve/hull_surface.h"
#include "carve/surface_cloud_io.h"
#include "common/atomic_file.h"
#include "common/input_error.h"
#include "session/occupancy_io.h"
#include "session/session.h"
#include "session/session_layout.h"
#include "skeleton/template_io.h"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <sstream>

namespace hullcap {

namespace fs = std::filesystem;

namespace {

std::string HullDir(const std::string& session_dir, const TrackOptions& o) {
  return o.hull_dir.empty() ? SessionLayout(session_dir).HullsDir() : o.hull_dir;
}
std::string OutDir(const std::string& session_dir, const TrackOptions& o) {
  return o.out_dir.empty() ? SessionLayout(session_dir).TrackingDir() : o.out_dir;
}

nlohmann::json ScheduleJson(const IcpSchedule& s) {
  return {{"start_distance", s.start_distance}, {"end_distance", s.end_distance}, {"shrink", s.shrink},
          {"normal_min_dot", s.normal_min_dot}, {"trim_fraction", s.trim_fraction},
          {"model_to_data", s.model_to_data},   {"data_to_model", s.data_to_model},
          {"max_iterations", s.max_iterations}, {"max_samples", s.max_samples},
          {"max_data_points", s.max_data_points}, {"converged_angle", s.converged_angle},
          {"converged_shift", s.converged_shift}, {"point_to_point_weight", s.point_to_point_weight},
          {"damping", s.damping}};
}

}  // namespace

std::string TrackOptions::Check() const {
  const std::string f = fit.Check();
  if (!f.empty()) return "fit: " + f;
  const std::string m = model.Check();
  if (!m.empty()) return "model: " + m;
  if (frame_count < -1 || frame_count == 0) return "'frame_count' must be positive or -1 (all).";
  return "";
}

std::string TrackOptionsToJson(const TrackOptions& o) {
  const FrameFitOptions& f = o.fit;
  nlohmann::json j;
  j["format"] = "hullcap-track-options/1";
  j["from_previous"] = o.from_previous;
  j["first_frame"] = o.first_frame;
  j["frame_count"] = o.frame_count;
  j["hull_dir"] = o.hull_dir;
  j["out_dir"] = o.out_dir;
  j["model"] = {{"sample_spacing", o.model.sample_spacing},
                {"min_samples", o.model.min_samples},
                {"pairing_spacing", o.model.pairing_spacing}};
  j["fit"] = {{"root", ScheduleJson(f.root)},
              {"segment", ScheduleJson(f.segment)},
              {"root_refit_start_distance", f.root_refit_start_distance},
              {"root_yaw_candidates", f.root_yaw_candidates},
              {"root_ranking_iterations", f.root_ranking_iterations},
              {"root_hypotheses", f.root_hypotheses},
              {"start_pose_first", f.start_pose_first},
              {"accept_segment_ratio", f.accept_segment_ratio},
              {"root_trunk_segments", f.root_trunk_segments},
              {"data_spacing", f.data_spacing},
              {"claim_distance", f.claim_distance},
              {"claim_normal_dot", f.claim_normal_dot},
              {"coarse_starts", f.coarse_starts},
              {"coarse_accept_ratio", f.coarse_accept_ratio},
              {"coarse_directions", f.coarse_directions},
              {"coarse_gate", f.coarse_gate},
              {"segment_retry_ratio", f.segment_retry_ratio},
              {"poor_inlier_ratio", f.poor_inlier_ratio},
              {"failed_inlier_ratio", f.failed_inlier_ratio},
              {"segment_poor_ratio", f.segment_poor_ratio},
              {"inlier_distance", f.inlier_distance},
              {"min_data_points", f.min_data_points},
              {"recover", f.recover},
              {"limb_recovery_starts", f.limb_recovery_starts},
              {"limb_recovery_only", f.limb_recovery_only},
              {"recovery",
               {{"other_solved", f.recovery.other_solved}, {"wide_bases", f.recovery.wide_bases},
                {"wide_drops", f.recovery.wide_drops}, {"wide_backs", f.recovery.wide_backs},
                {"wide_pitches_degrees", f.recovery.wide_pitches_degrees}, {"wide_solved", f.recovery.wide_solved}}},
              {"refine",
               {{"iterations", f.refine.iterations}, {"gate", f.refine.gate},
                {"label_distance", f.refine.label_distance}, {"normal_min_dot", f.refine.normal_min_dot},
                {"trim_fraction", f.refine.trim_fraction}, {"robust_scale", f.refine.robust_scale},
                {"point_to_point_weight", f.refine.point_to_point_weight}, {"damping", f.refine.damping},
                {"max_samples", f.refine.max_samples}, {"max_data_points", f.refine.max_data_points},
                {"coarse_iterations", f.refine.coarse_iterations}, {"coarse_data_points", f.refine.coarse_data_points},
                {"label_every", f.refine.label_every},
                {"converged_angle", f.refine.converged_angle}, {"converged_shift", f.refine.converged_shift}}},
              {"dof", {{"direction_weight", f.dof.direction_weight}, {"enforce_limits", f.dof.enforce_limits}}}};
  return j.dump(1) + "\n";
}

bool LoadHullSurface(const std::string& hull_dir, int frame, std::vector<Eigen::Vector3f>* points,
                     std::vector<Eigen::Vector3f>* normals, std::string* file, std::string* why) {
  const std::string ply = HullFiles(hull_dir).Surface(frame);
  const std::string occ = HullFiles(hull_dir).Occupancy(frame);
  std::string problems;
  if (fs::exists(ply)) {
    try {
      SurfaceCloud c = LoadSurfaceCloud(ply);
      *points = std::move(c.points);
      *normals = std::move(c.normals);
      *file = ply;
      return true;
    } catch (const InputError& e) {
      problems = e.what();
    }
  }
  if (fs::exists(occ)) {
    try {
      SurfaceCloud c = ExtractSurface(LoadOccupancy(occ));
      *points = std::move(c.points);
      *normals = std::move(c.normals);
      *file = occ;
      return true;
    } catch (const InputError& e) {
      problems += (problems.empty() ? "" : "; ") + std::string(e.what());
    }
  }
  *why = problems.empty() ? "frame " + std::to_string(frame) + " has no hull (neither " + ply + " nor " + occ + ")"
                          : "frame " + std::to_string(frame) + ": " + problems;
  return false;
}

std::string TrackSessionResult::Summary() const {
  std::ostringstream s;
  const int n = int(frames.size());
  char buf[256];
  std::snprintf(buf, sizeof buf, "%d frames: %d ok, %d poor, %d failed (%d without a hull); %.1f ms per frame", n, ok,
                poor, failed, missing_hulls, n ? 1000 * seconds / n : 0.0);
  s << buf << "\n";
  double inl = 0, res = 0;
  int fitted = 0;
  for (const TrackedFrame& t : frames)
    if (t.fit.status != FitStatus::kFailed) {
      inl += t.fit.inlier_ratio;
      res += t.fit.residual_rms;
      ++fitted;
    }
  if (fitted) {
    std::snprintf(buf, sizeof buf, "mean inlier ratio %.1f%%, mean residual %.1f mm", 100 * inl / fitted,
                  1000 * res / fitted);
    s << buf << "\n";
  }
  int shown = 0;
  for (const TrackedFrame& t : frames) {
    if (t.fit.status == FitStatus::kOk) continue;
    if (shown++ == 8) {
      s << "(more flagged frames in tracking.json)\n";
      break;
    }
    s << "frame " << t.frame << " " << ToString(t.fit.status) << ": " << t.fit.reason << "\n";
  }
  s << "written to " << out_dir;
  return s.str();
}

TrackSessionResult TrackSession(const std::string& session_dir, const std::string& template_path,
                                const TrackOptions& options, const std::function<void(int, int)>& progress) {
  const std::string problem = options.Check();
  if (!problem.empty()) throw InputError("track options: " + problem);
  return TrackStage(std::make_shared<const Session>(Session::Open(session_dir)), template_path, options).TrackAll(progress);
}

std::string TrackHullDir(const std::string& session_dir, const TrackOptions& options) {
  return HullDir(session_dir, options);
}
std::string TrackOutDir(const std::string& session_dir, const TrackOptions& options) {
  return OutDir(session_dir, options);
}

void WriteTrackSummary(const KinematicModel& model, const std::vector<TrackedFrame>& frames,
                       const std::string& session_dir, const std::string& template_path,
                       const TemplateProvenance& provenance, double fps, const TrackOptions& options,
                       double seconds) {
  const std::string out = OutDir(session_dir, options);
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw InputError("track: cannot create " + out + " (" + ec.message() + ").");
  WriteFileAtomically(TrackingFiles(out).Options(), TrackOptionsToJson(options));
  TrackingRunInfo info;
  info.session = session_dir;
  info.template_path = template_path;
  info.provenance = provenance;
  info.fps = fps;
  info.options_json = TrackOptionsToJson(options);
  info.seconds = seconds;
  WriteTrackingSummary(model, frames, info, out);
}

}  // namespace hullcap
