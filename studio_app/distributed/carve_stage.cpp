#include "studio_app/distributed/carve_stage.h"

#include "common/atomic_file.h"
#include "common/json_integer.h"
#include "common/input_error.h"
#include "rigs/voxel_grid.h"
#include "studio_app/distributed/fingerprint.h"

#include <nlohmann/json.hpp>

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

// The plan (rig, grid, keyer flags) is read once per process; each frame is CarveSessionFrame, its
// entry of carve.json the record.
CarveStage MakeCarveStage(std::shared_ptr<const Session> session, const SessionCarveOptions& base) {
  const std::string dir = session->dir();
  auto plan = std::make_shared<const CarveSessionPlan>(PlanCarveSession(dir, base));
  const std::string out = plan->out_dir;
  const std::string options_json = CarveOptionsToJson(base);
  CarveStage stage;
  for (int f = plan->first_frame; f < plan->end_frame; ++f) stage.frames.push_back(f);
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
  task.run = [plan, dir](int frame) {
    std::vector<std::string> files;
    std::string entry;
    const FrameCarveRecord rec = CarveSessionFrame(*plan, frame, &files, &entry);
    FrameOutcome outcome;
    for (const std::string& f : files) outcome.outputs.push_back(OutputPath(dir, f));
    outcome.record_json = entry;
    if (rec.flagged) {
      outcome.status = FrameStatus::kFlagged;
      std::string why = rec.result.reason;
      for (const UnknownCamera& u : rec.unknown_cameras) why += (why.empty() ? "" : "; ") + u.camera + " silhouette " + u.why;
      outcome.message = "carve frame " + std::to_string(frame) + ": " + why;
    }
    return outcome;
  };
  auto result = stage.result;
  task.finish = [plan, out, options_json, result](const std::vector<FrameRecord>& records) {
    std::vector<std::string> entries;
    *result = SessionCarveResult();
    result->out_dir = out;
    for (const FrameRecord& r : records) {
      if (r.status != FrameStatus::kOk && r.status != FrameStatus::kFlagged) continue;
      entries.push_back(r.record_json);
      result->records.push_back(CarveRecordFromJson(r.record_json, "carve frame " + std::to_string(r.frame)));
      ++result->frames;
      result->flagged += r.status == FrameStatus::kFlagged;
    }
    WriteFileAtomically(out + "/carve_options.json", options_json);
    WriteCarveIndex(*plan, entries, result->frames, result->flagged, result->frames == int(records.size()));
  };
  return stage;
}

}  // namespace hullcap::distributed
