#include "carve/session_carver.h"

#include "carve/carve_stage.h"
#include "common/atomic_file.h"
#include "common/input_error.h"
#include "common/json_integer.h"
#include "session/session.h"
#include "session/session_layout.h"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>

namespace fs = std::filesystem;

namespace hullcap {

namespace {

CarveStatus ParseCarveStatus(const std::string& text, const std::string& source) {
  for (CarveStatus s : {CarveStatus::kOk, CarveStatus::kEmptyHull, CarveStatus::kTouchesBoundary,
                        CarveStatus::kTooFewSilhouettes})
    if (text == ToString(s)) return s;
  throw InputError(source + ": unknown carve status '" + text + "'");
}
nlohmann::json Vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

nlohmann::json OptionsJson(const SessionCarveOptions& o) {
  const CarveOptions& c = o.carve;
  nlohmann::json j;
  j["format"] = "hullcap-carve-options/1";
  j["voxel_size"] = c.voxel_size;
  j["carver"] = ToString(c.carver);
  j["max_rejections"] = c.max_rejections;
  j["min_views"] = c.min_views;
  j["accept_threshold"] = c.accept_threshold;
  j["dilate_pixels"] = c.dilate_pixels;
  j["top_cell_voxels"] = c.top_cell_voxels;
  j["suspect_fraction"] = c.suspect_fraction;
  j["floor_is_boundary"] = c.floor_is_boundary;
  j["surface"] = c.surface;
  j["mesh"] = c.mesh;
  j["mesh_smoothing"] = c.mesh_smoothing;
  j["first_frame"] = o.first_frame;
  j["frame_count"] = o.frame_count;
  j["write_occupancy"] = o.write_occupancy;
  j["write_surface"] = o.write_surface;
  j["write_ply"] = o.write_ply;
  j["write_obj"] = o.write_obj;
  return j;
}

nlohmann::json RecordJson(const FrameCarveRecord& rec) {
  const CarveResult& r = rec.result;
  nlohmann::json j;
  j["frame"] = rec.frame;
  j["status"] = ToString(r.status);
  j["flagged"] = rec.flagged;
  j["reason"] = r.reason;
  j["warnings"] = r.warnings;
  nlohmann::json unknown = nlohmann::json::array();
  for (const UnknownCamera& u : rec.unknown_cameras) unknown.push_back({{"camera", u.camera}, {"why", u.why}});
  j["unknown_cameras"] = unknown;
  j["voxels"] = r.occupied_voxels;
  j["volume_m3"] = r.volume_m3;
  j["mesh_volume_m3"] = r.mesh_volume_m3;
  j["surface_area_m2"] = r.surface_area_m2;
  j["bbox_min"] = Vec(r.bbox_min);
  j["bbox_max"] = Vec(r.bbox_max);
  j["touched_faces"] = r.touched_faces;
  j["surface_points"] = r.surface_voxels;
  j["triangles"] = r.mesh.triangles.size();
  j["cameras_used"] = r.cameras_used;
  nlohmann::json cams = nlohmann::json::array();
  for (const CameraAgreement& c : r.cameras)
    cams.push_back({{"camera", c.camera}, {"used", c.used}, {"votes_against", c.votes_against}, {"disagreement", c.disagreement}});
  j["cameras"] = cams;
  j["suspect_camera"] = r.suspect_camera >= 0 ? nlohmann::json(r.cameras[r.suspect_camera].camera) : nlohmann::json(nullptr);
  if (rec.truth) {
    const HullAccuracy& a = *rec.truth;
    j["truth"] = {{"true_voxels", a.true_voxels},         {"contained_fraction", a.contained_fraction},
                  {"missed", a.missed},                   {"phantom", a.phantom},
                  {"phantom_volume_m3", a.phantom_volume_m3}, {"phantom_ratio", a.phantom_ratio}};
  }
  j["carve_ms"] = r.carve_ms;
  j["surface_ms"] = r.surface_ms;
  j["mesh_ms"] = r.mesh_ms;
  return j;
}

}  // namespace

std::string SessionCarveOptions::Check() const {
  if (const std::string e = carve.Check(); !e.empty()) return e;
  if (frame_count < -1 || frame_count == 0) return "frame_count must be positive (or -1 for all frames)";
  if (write_ply || write_obj)
    if (!carve.mesh) return "write_ply/write_obj need carve.mesh";
  if (write_surface && !carve.surface) return "write_surface needs carve.surface";
  return {};
}

std::string CarveOptionsToJson(const SessionCarveOptions& options) { return OptionsJson(options).dump(2) + "\n"; }

std::string SessionCarveResult::Summary() const {
  std::string s = "carved " + std::to_string(frames) + " frames into " + out_dir + ", " + std::to_string(flagged) + " flagged";
  double vol = 0, area = 0, ms = 0;
  int n = 0;
  std::map<std::string, int> suspects, statuses;
  double worst_contained = 2, phantom = 0;
  int truths = 0, truths_without_hull = 0;
  for (const FrameCarveRecord& r : records) {
    if (r.result.occupied_voxels > 0) {
      vol += r.result.volume_m3;
      area += r.result.surface_area_m2;
      ++n;
    }
    ms += r.result.carve_ms;
    if (r.result.suspect_camera >= 0) ++suspects[r.result.cameras[r.result.suspect_camera].camera];
    if (r.result.status != CarveStatus::kOk) ++statuses[ToString(r.result.status)];
    if (r.truth && r.result.occupied_voxels == 0) {
      ++truths_without_hull;  // flagged already; containing 0% of the body would only hide the others
    } else if (r.truth) {
      worst_contained = std::min(worst_contained, r.truth->contained_fraction);
      phantom += r.truth->phantom_volume_m3;
      ++truths;
    }
  }
  char buf[256];
  if (n) {
    std::snprintf(buf, sizeof buf, "\n  mean hull volume %.1f L, mean mesh area %.3f m2, mean carve %.1f ms/frame", 1000.0 * vol / n,
                  area / n, frames ? ms / frames : 0.0);
    s += buf;
  }
  for (const auto& [status, count] : statuses) s += "\n  " + std::to_string(count) + " frame(s) " + status;
  for (const auto& [cam, count] : suspects)
    s += "\n  camera " + cam + " was the suspect camera in " + std::to_string(count) + " frame(s)";
  if (truths) {
    std::snprintf(buf, sizeof buf, "\n  against ground truth (%d frames): worst containment %.3f%%, mean phantom volume %.2f L",
                  truths, 100.0 * worst_contained, 1000.0 * phantom / truths);
    s += buf;
  }
  if (truths_without_hull) {
    s += "\n  " + std::to_string(truths_without_hull) + " frame(s) with ground truth but no hull are not in those figures";
  }
  return s;
}

std::string FrameCarveRecordJson(const FrameCarveRecord& record) { return RecordJson(record).dump(); }

FrameCarveRecord FrameCarveRecordFromJson(const std::string& json_text, const std::string& source) {
  FrameCarveRecord rec;
  try {
    const nlohmann::json j = nlohmann::json::parse(json_text);
    rec.frame = JsonInteger<int>(j.at("frame"), source + ": field 'frame'");
    rec.flagged = j.at("flagged").get<bool>();
    CarveResult& r = rec.result;
    r.status = ParseCarveStatus(j.at("status").get<std::string>(), source);
    r.reason = j.value("reason", "");
    r.occupied_voxels = JsonInteger<decltype(r.occupied_voxels)>(j.at("voxels"), source + ": field 'voxels'");
    r.volume_m3 = j.at("volume_m3").get<double>();
    r.surface_area_m2 = j.at("surface_area_m2").get<double>();
    r.carve_ms = j.value("carve_ms", 0.0);
    for (const auto& u : j.value("unknown_cameras", nlohmann::json::array()))
      rec.unknown_cameras.push_back({u.value("camera", ""), u.value("why", "")});
    r.suspect_camera = -1;
    const nlohmann::json suspect = j.value("suspect_camera", nlohmann::json());
    for (const auto& c : j.value("cameras", nlohmann::json::array())) {
      CameraAgreement a;
      a.camera = c.value("camera", "");
      a.used = c.value("used", false);
      a.votes_against = JsonIntegerOr(c, "votes_against", std::int64_t(0), source + ": camera field");
      a.disagreement = c.value("disagreement", 0.0);
      if (suspect.is_string() && suspect.get<std::string>() == a.camera) r.suspect_camera = int(r.cameras.size());
      r.cameras.push_back(a);
    }
    if (j.contains("truth")) {
      const nlohmann::json& t = j.at("truth");
      HullAccuracy a;
      a.true_voxels = JsonIntegerOr(t, "true_voxels", std::int64_t(0), source + ": truth field");
      a.contained_fraction = t.value("contained_fraction", 0.0);
      a.missed = JsonIntegerOr(t, "missed", std::int64_t(0), source + ": truth field");
      a.phantom = JsonIntegerOr(t, "phantom", std::int64_t(0), source + ": truth field");
      a.phantom_volume_m3 = t.value("phantom_volume_m3", 0.0);
      a.phantom_ratio = t.value("phantom_ratio", 0.0);
      rec.truth = a;
    }
  } catch (const nlohmann::json::exception& e) {
    throw InputError(source + ": not a carve.json frame entry (" + e.what() + ")");
  }
  return rec;
}


void WriteCarveIndexFile(const std::string& path, const std::string& session_dir, const SessionCarveOptions& options,
                         const VoxelGrid& grid, const std::vector<std::string>& entries, int frames_carved,
                         int frames_flagged, bool complete) {
  nlohmann::json frames = nlohmann::json::array();
  for (const std::string& e : entries) frames.push_back(nlohmann::json::parse(e));
  nlohmann::json j;
  j["format"] = "hullcap-hulls/1";
  j["session"] = session_dir;
  j["complete"] = complete;
  j["options"] = OptionsJson(options);
  j["grid"] = {{"origin", Vec(grid.origin)}, {"voxel_size", grid.voxel_size}, {"dims", {grid.dims.x(), grid.dims.y(), grid.dims.z()}}};
  j["frames_carved"] = frames_carved;
  j["frames_flagged"] = frames_flagged;
  j["frames"] = std::move(frames);
  WriteFileAtomically(path, j.dump(1) + "\n");
}

SessionCarveResult CarveSession(const std::string& session_dir, const SessionCarveOptions& options,
                                const std::function<void(int, int)>& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  const CarveStage stage(std::make_shared<const Session>(Session::Open(session_dir)), options);
  SessionCarveResult out;
  out.out_dir = stage.out_dir();
  WriteFileAtomically(HullFiles(out.out_dir).Options(), CarveOptionsToJson(options));
  std::vector<std::string> entries;
  const int total = int(stage.frames().size());
  for (int frame : stage.frames()) {
    FrameCarveRecord rec;
    entries.push_back(stage.RunFrame(frame, &rec).record_json);
    ++out.frames;
    out.flagged += rec.flagged;
    out.records.push_back(std::move(rec));
    if (out.frames % 10 == 0) stage.WriteIndex(entries, out.frames, out.flagged, false);  // a crash keeps what was done
    if (progress) progress(out.frames, total);
  }
  stage.WriteIndex(entries, out.frames, out.flagged, true);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace hullcap
