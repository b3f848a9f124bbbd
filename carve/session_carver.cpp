#include "carve/session_carver.h"

#include "carve/carve_frameset.h"
#include "carve/mesh_io.h"
#include "carve/surface_cloud_io.h"
#include "common/atomic_file.h"
#include "common/free_space.h"
#include "common/image_file.h"
#include "common/input_error.h"
#include "session/session.h"

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <tbb/parallel_for.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>

namespace fs = std::filesystem;

namespace hullcap {

namespace {

std::string FrameName(int frame) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%06d", frame);
  return buf;
}

// Unusable silhouettes listed in the keyer's silhouettes/keying.json ("hullcap-keying/1"): per
// camera ("name"), per frame the flag names. The flags that make a silhouette unusable for carving
// are those of capture/keying's kUnusableFlags; the others ("chroma_only", "touches_border") are
// informational. The file is optional (silhouettes from elsewhere).
std::map<std::pair<std::string, int>, std::string> ReadKeyingFlags(const std::string& path) {
  static const char* const kUnusable[] = {"missing", "wrong_size", "empty", "all_foreground", "dark"};
  std::map<std::pair<std::string, int>, std::string> flags;
  if (!fs::exists(path)) return flags;
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(ReadFile(path));
  } catch (const nlohmann::json::exception& e) {
    throw InputError("keying file '" + path + "' is not valid JSON (" + e.what() + ")");
  }
  if (!j.is_object() || !j.contains("cameras") || !j["cameras"].is_array())
    throw InputError("keying file '" + path + "' has no 'cameras' list");
  for (const auto& cam : j["cameras"]) {
    if (!cam.is_object() || !cam.contains("name") || !cam["name"].is_string() || !cam.contains("frames")) continue;
    const std::string name = cam["name"].get<std::string>();
    for (const auto& f : cam["frames"]) {
      if (!f.is_object() || !f.contains("frame") || !f["frame"].is_number_integer() || !f.contains("flags")) continue;
      std::string why;
      for (const auto& flag : f["flags"])
        if (flag.is_string())
          for (const char* u : kUnusable)
            if (flag.get<std::string>() == u) why += (why.empty() ? "" : ", ") + flag.get<std::string>();
      if (!why.empty()) {
        if (f.contains("warning") && f["warning"].is_string()) why += " (" + f["warning"].get<std::string>() + ")";
        flags[{name, f["frame"].get<int>()}] = why;
      }
    }
  }
  return flags;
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

struct CarveSessionModels {
  Rig rig;
  VoxelGrid grid;
  std::map<std::pair<std::string, int>, std::string> keyer_flags;
};

CarveSessionPlan PlanCarveSession(const std::string& session_dir, const SessionCarveOptions& options) {
  if (const std::string e = options.Check(); !e.empty()) throw InputError("carve options: " + e);
  const Session session = Session::Open(session_dir);
  const std::string sil_dir = session_dir + "/silhouettes";
  if (!fs::is_directory(sil_dir))
    throw InputError("session '" + session_dir + "' has no silhouettes/ folder: run 'hullcap key' first");
  const int first = options.first_frame >= 0 ? options.first_frame : session.first_frame();
  if (first < session.first_frame() || first >= session.end_frame())
    throw InputError("first frame " + std::to_string(first) + " is outside the session's frames " +
                     std::to_string(session.first_frame()) + ".." + std::to_string(session.end_frame() - 1));
  CarveSessionPlan plan;
  plan.session_dir = session_dir;
  plan.options = options;
  plan.first_frame = first;
  plan.end_frame = options.frame_count > 0 ? std::min(session.end_frame(), first + options.frame_count) : session.end_frame();
  auto models = std::make_shared<CarveSessionModels>();
  models->rig = session.rig();
  models->keyer_flags = ReadKeyingFlags(sil_dir + "/keying.json");
  models->grid = VoxelGrid::Over(models->rig.capture_volume, options.carve.voxel_size);
  plan.models = models;
  plan.out_dir = options.out_dir.empty() ? session_dir + "/hulls" : options.out_dir;
  // At least a square metre of surface per frame, 12 bytes a surface voxel (a body has about two).
  const double v = options.carve.voxel_size;
  RequireFreeSpace(plan.out_dir, std::uintmax_t(double(plan.end_frame - first) * 12.0 / (v * v)),
                   "the hulls of " + std::to_string(plan.end_frame - first) + " frames");
  std::error_code ec;
  fs::create_directories(plan.out_dir, ec);
  if (ec) throw InputError("cannot create hull folder '" + plan.out_dir + "': " + ec.message());
  return plan;
}

FrameCarveRecord CarveSessionFrame(const CarveSessionPlan& plan, int frame, std::vector<std::string>* files,
                                   std::string* entry_json) {
  const SessionCarveOptions& options = plan.options;
  const Rig& rig = plan.models->rig;
  const VoxelGrid& grid = plan.models->grid;
  const auto& keyer_flags = plan.models->keyer_flags;
  const std::string sil_dir = plan.session_dir + "/silhouettes";
  FrameCarveRecord rec;
  rec.frame = frame;
  const int n = rig.CameraCount();
  std::vector<cv::Mat> masks(static_cast<std::size_t>(n));
  std::vector<std::string> why(static_cast<std::size_t>(n));
  tbb::parallel_for(0, n, [&](int c) {
    const Camera& cam = rig.cameras[c];
    const auto flag = keyer_flags.find({cam.name, frame});
    if (flag != keyer_flags.end()) {
      why[c] = "flagged by the keyer: " + flag->second;
      return;
    }
    const std::string path = sil_dir + "/" + cam.name + "/" + FrameName(frame) + ".png";
    if (!fs::exists(path)) {
      why[c] = "missing";
      return;
    }
    ImageRead ir = ReadImageFile(path, cv::IMREAD_UNCHANGED, cam.width, cam.height);
    if (!ir.ok()) {
      why[c] = ir.status == ImageReadStatus::kWrongSize ? ir.why : "unreadable or truncated";
      return;
    }
    cv::Mat m = std::move(ir.image);
    if (m.depth() != CV_8U) {
      why[c] = "not an 8-bit image";
      return;
    }
    if (m.channels() == 3) cv::cvtColor(m, m, cv::COLOR_BGR2GRAY);
    else if (m.channels() == 4) cv::cvtColor(m, m, cv::COLOR_BGRA2GRAY);
    if (m.cols != cam.width || m.rows != cam.height) {
      why[c] = "wrong size " + std::to_string(m.cols) + "x" + std::to_string(m.rows);
      return;
    }
    masks[c] = m;
  });
  for (int c = 0; c < n; ++c)
    if (!why[c].empty()) rec.unknown_cameras.push_back({rig.cameras[c].name, why[c]});
  rec.result = CarveFrameset(rig, masks, options.carve);
  for (const UnknownCamera& u : rec.unknown_cameras)
    for (std::string& w : rec.result.warnings)
      if (w.find("camera " + u.camera + " ") == 0) w = "camera " + u.camera + " silhouette " + u.why + ": treated as unknown";
  rec.flagged = rec.result.flagged() || !rec.unknown_cameras.empty();

  const std::string base = plan.out_dir + "/" + FrameName(frame);
  const auto wrote = [files](const std::string& path) {
    if (files) files->push_back(path);
  };
  if (options.write_occupancy) SaveOccupancy(rec.result.occupancy, base + ".occ"), wrote(base + ".occ");
  if (options.write_surface && rec.result.surface.size())
    SaveSurfaceCloud(rec.result.surface, base + "_surface.ply"), wrote(base + "_surface.ply");
  if (options.write_ply && !rec.result.mesh.empty()) SaveMesh(rec.result.mesh, base + ".ply"), wrote(base + ".ply");
  if (options.write_obj && !rec.result.mesh.empty()) SaveMesh(rec.result.mesh, base + ".obj"), wrote(base + ".obj");
  const std::string truth_path = plan.session_dir + "/ground_truth/occupancy/" + FrameName(frame) + ".occ";
  if (fs::exists(truth_path)) {
    const OccupancyGrid truth = LoadOccupancy(truth_path);
    if (truth.grid.dims == grid.dims && std::abs(truth.grid.voxel_size - grid.voxel_size) < 1e-9)
      rec.truth = CompareToTruth(rec.result.occupancy, truth);
  }
  // Keep the figures, release the bulk.
  rec.result.occupancy.occupied = {};
  rec.result.surface = {};
  const std::size_t triangles = rec.result.mesh.triangles.size();
  rec.result.mesh = {};
  if (entry_json) {
    nlohmann::json fj = RecordJson(rec);
    fj["triangles"] = triangles;
    *entry_json = fj.dump();
  }
  return rec;
}

void WriteCarveIndex(const CarveSessionPlan& plan, const std::vector<std::string>& entries, int frames_carved,
                     int frames_flagged, bool complete) {
  const VoxelGrid& grid = plan.models->grid;
  nlohmann::json frames = nlohmann::json::array();
  for (const std::string& e : entries) frames.push_back(nlohmann::json::parse(e));
  nlohmann::json j;
  j["format"] = "hullcap-hulls/1";
  j["session"] = plan.session_dir;
  j["complete"] = complete;
  j["options"] = OptionsJson(plan.options);
  j["grid"] = {{"origin", Vec(grid.origin)}, {"voxel_size", grid.voxel_size}, {"dims", {grid.dims.x(), grid.dims.y(), grid.dims.z()}}};
  j["frames_carved"] = frames_carved;
  j["frames_flagged"] = frames_flagged;
  j["frames"] = std::move(frames);
  WriteFileAtomically(plan.out_dir + "/carve.json", j.dump(1) + "\n");
}

SessionCarveResult CarveSession(const std::string& session_dir, const SessionCarveOptions& options,
                                const std::function<void(int, int)>& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  const CarveSessionPlan plan = PlanCarveSession(session_dir, options);
  SessionCarveResult out;
  out.out_dir = plan.out_dir;
  WriteFileAtomically(out.out_dir + "/carve_options.json", CarveOptionsToJson(options));
  std::vector<std::string> entries;
  const int first = plan.first_frame, end = plan.end_frame, total = end - first;
  for (int frame = first; frame < end; ++frame) {
    std::string entry;
    FrameCarveRecord rec = CarveSessionFrame(plan, frame, nullptr, &entry);
    entries.push_back(std::move(entry));
    ++out.frames;
    out.flagged += rec.flagged;
    out.records.push_back(std::move(rec));
    if ((frame - first) % 10 == 9) WriteCarveIndex(plan, entries, out.frames, out.flagged, false);  // a crash keeps what was done
    if (progress) progress(frame - first + 1, total);
  }
  WriteCarveIndex(plan, entries, out.frames, out.flagged, true);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace hullcap
