#include "studio_app/distributed/carve_stage.h"

#include "rigs/atomic_file.h"
#include "rigs/input_error.h"
#include "rigs/voxel_grid.h"
#include "studio_app/distributed/fingerprint.h"

#include <nlohmann/json.hpp>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <map>

namespace hullcap::distributed {

namespace {
namespace fs = std::filesystem;

std::string FrameName(int frame) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%06d", frame);
  return buf;
}

CarveStatus ParseCarveStatus(const std::string& text, const std::string& source) {
  for (CarveStatus s : {CarveStatus::kOk, CarveStatus::kEmptyHull, CarveStatus::kTouchesBoundary,
                        CarveStatus::kTooFewSilhouettes})
    if (text == ToString(s)) return s;
  throw InputError(source + ": unknown carve status '" + text + "'");
}
// Per frame, what silhouettes/keying.json says about it (every camera's flags and warning), so that a
// frame is carved again when its keying changed, not whenever keying.json was rewritten (every run of
// `hullcap key` rewrites it). A file that is missing or not JSON enters as a whole (CarveSession
// reports the latter).
std::map<int, std::string> KeyingPerFrame(const std::string& path, std::string* whole) {
  std::map<int, std::string> per_frame;
  *whole = "";
  if (!fs::exists(path)) return per_frame;
  try {
    const nlohmann::json j = nlohmann::json::parse(ReadFile(path));
    for (const auto& cam : j.at("cameras")) {
      const std::string name = cam.value("name", "");
      for (const auto& f : cam.at("frames"))
        per_frame[f.at("frame").get<int>()] += name + ":" + f.value("flags", nlohmann::json::array()).dump() + ":" +
                                               f.value("warning", "") + "\n";
    }
  } catch (const std::exception&) {
    per_frame.clear();
    *whole = ReadFile(path);
  }
  return per_frame;
}
}  // namespace

FrameCarveRecord CarveRecordFromJson(const std::string& json_text, const std::string& source) {
  FrameCarveRecord rec;
  try {
    const nlohmann::json j = nlohmann::json::parse(json_text);
    rec.frame = j.at("frame").get<int>();
    rec.flagged = j.at("flagged").get<bool>();
    CarveResult& r = rec.result;
    r.status = ParseCarveStatus(j.at("status").get<std::string>(), source);
    r.reason = j.value("reason", "");
    r.occupied_voxels = j.at("voxels").get<decltype(r.occupied_voxels)>();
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
      a.votes_against = c.value("votes_against", std::int64_t(0));
      a.disagreement = c.value("disagreement", 0.0);
      if (suspect.is_string() && suspect.get<std::string>() == a.camera) r.suspect_camera = int(r.cameras.size());
      r.cameras.push_back(a);
    }
    if (j.contains("truth")) {
      const nlohmann::json& t = j.at("truth");
      HullAccuracy a;
      a.true_voxels = t.value("true_voxels", std::int64_t(0));
      a.contained_fraction = t.value("contained_fraction", 0.0);
      a.missed = t.value("missed", std::int64_t(0));
      a.phantom = t.value("phantom", std::int64_t(0));
      a.phantom_volume_m3 = t.value("phantom_volume_m3", 0.0);
      a.phantom_ratio = t.value("phantom_ratio", 0.0);
      rec.truth = a;
    }
  } catch (const nlohmann::json::exception& e) {
    throw InputError(source + ": not a carve.json frame entry (" + e.what() + ")");
  }
  return rec;
}

// One frame at a time: CarveSession over that frame alone, into a scratch folder of this process,
// whose hull files are then renamed into the hull folder (each was complete in the scratch folder).
CarveStage MakeCarveStage(std::shared_ptr<const Session> session, const SessionCarveOptions& base) {
  if (const std::string e = base.Check(); !e.empty()) throw InputError("carve options: " + e);
  const std::string dir = session->dir();
  const std::string out = base.out_dir.empty() ? dir + "/hulls" : base.out_dir;
  const std::string options_json = CarveOptionsToJson(base);
  if (!fs::is_directory(dir + "/silhouettes"))
    throw InputError("session '" + dir + "' has no silhouettes/ folder: run 'hullcap key' first");
  const int first = base.first_frame >= 0 ? base.first_frame : session->first_frame();
  if (first < session->first_frame() || first >= session->end_frame())
    throw InputError("first frame " + std::to_string(first) + " is outside the session's frames " +
                     std::to_string(session->first_frame()) + ".." + std::to_string(session->end_frame() - 1));
  const int end = base.frame_count > 0 ? std::min(session->end_frame(), first + base.frame_count) : session->end_frame();
  CarveStage stage;
  for (int f = first; f < end; ++f) stage.frames.push_back(f);
  FrameTask& task = stage.task;
  task.stage = "carve";
  task.base_dir = dir;
  task.ledger_dir = out + "/frame_records";
  task.output_dirs = {out};
  std::string keying_whole;
  auto keying = std::make_shared<const std::map<int, std::string>>(KeyingPerFrame(dir + "/silhouettes/keying.json", &keying_whole));
  task.fingerprint = [session, dir, options_json, keying, keying_whole](int frame) {
    Fingerprint fp(dir);
    fp.Add("options", options_json);
    fp.AddFile(dir + "/" + session->info().rig_file);
    const auto k = keying->find(frame);  // the keyer's flags of this frame
    fp.Add("keying", keying_whole.empty() ? (k == keying->end() ? std::string("none") : k->second) : keying_whole);
    for (const Camera& c : session->rig().cameras) fp.AddFile(dir + "/silhouettes/" + c.name + "/" + FrameName(frame) + ".png");
    fp.AddFile(dir + "/ground_truth/occupancy/" + FrameName(frame) + ".occ");
    return fp.Digest();
  };
  task.run = [dir, out, base](int frame) {
    const std::string scratch = out + "/.frame-" + FrameName(frame) + "-" + std::to_string(::getpid());
    std::error_code ec;
    fs::remove_all(scratch, ec);
    SessionCarveOptions o = base;
    o.first_frame = frame;
    o.frame_count = 1;
    o.out_dir = scratch;
    CarveSession(dir, o);
    const nlohmann::json index = nlohmann::json::parse(ReadFile(scratch + "/carve.json"));
    const nlohmann::json& entry = index.at("frames").at(0);
    FrameOutcome outcome;
    for (const auto& f : fs::directory_iterator(scratch)) {
      const std::string name = f.path().filename().string();
      if (name == "carve.json" || name == "carve_options.json") continue;
      fs::rename(f.path(), out + "/" + name);
      outcome.outputs.push_back(OutputPath(dir, out + "/" + name));
    }
    fs::remove_all(scratch, ec);
    outcome.record_json = entry.dump();
    if (entry.value("flagged", false)) {
      outcome.status = FrameStatus::kFlagged;
      std::string why = entry.value("reason", "");
      for (const auto& u : entry.value("unknown_cameras", nlohmann::json::array()))
        why += (why.empty() ? "" : "; ") + u.value("camera", "?") + " silhouette " + u.value("why", "?");
      outcome.message = "carve frame " + std::to_string(frame) + ": " + why;
    }
    return outcome;
  };
  auto result = stage.result;
  task.finish = [session, dir, out, base, options_json, result](const std::vector<FrameRecord>& records) {
    nlohmann::json frames = nlohmann::json::array();
    *result = SessionCarveResult();
    result->out_dir = out;
    int carved = 0, flagged = 0;
    for (const FrameRecord& r : records) {
      if (r.status != FrameStatus::kOk && r.status != FrameStatus::kFlagged) continue;
      frames.push_back(nlohmann::json::parse(r.record_json));
      result->records.push_back(CarveRecordFromJson(r.record_json, "carve frame " + std::to_string(r.frame)));
      ++carved;
      flagged += r.status == FrameStatus::kFlagged;
    }
    result->frames = carved;
    result->flagged = flagged;
    const VoxelGrid grid = VoxelGrid::Over(session->rig().capture_volume, base.carve.voxel_size);
    nlohmann::json j;  // the layout of CarveSession's carve.json
    j["format"] = "hullcap-hulls/1";
    j["session"] = dir;
    j["complete"] = carved == int(records.size());
    j["options"] = nlohmann::json::parse(options_json);
    j["grid"] = {{"origin", {grid.origin.x(), grid.origin.y(), grid.origin.z()}},
                 {"voxel_size", grid.voxel_size},
                 {"dims", {grid.dims.x(), grid.dims.y(), grid.dims.z()}}};
    j["frames_carved"] = carved;
    j["frames_flagged"] = flagged;
    j["frames"] = std::move(frames);
    std::error_code ec;
    fs::create_directories(out, ec);
    WriteFileAtomically(out + "/carve_options.json", options_json);
    WriteFileAtomically(out + "/carve.json", j.dump(1) + "\n");
    if (carved == int(records.size())) {  // scratch folders of processes killed mid-frame
      for (fs::directory_iterator it(out, ec), end; !ec && it != end; it.increment(ec))
        if (it->is_directory() && it->path().filename().string().rfind(".frame-", 0) == 0) fs::remove_all(it->path(), ec);
    }
  };
  return stage;
}

}  // namespace hullcap::distributed
