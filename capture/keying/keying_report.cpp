#include "capture/keying/keying_report.h"

#include "capture/keying/key_frame.h"
#include "common/atomic_file.h"
#include "common/input_error.h"

#include <nlohmann/json.hpp>

#include <cmath>

namespace hullcap::keying {
using ojson = nlohmann::ordered_json;

bool KeyedFrameRecord::usable() const { return (flags & kUnusableFlags) == 0; }

int CameraKeyingRecord::FlaggedFrames() const {
  int n = 0;
  for (const auto& f : frames) n += !f.usable();
  return n;
}

const CameraKeyingRecord* KeyingReport::Find(const std::string& camera) const {
  for (const auto& c : cameras)
    if (c.camera == camera) return &c;
  return nullptr;
}

std::uint32_t KeyingReport::Flags(const std::string& camera, int frame) const {
  const CameraKeyingRecord* c = Find(camera);
  if (!c) return kFlagMissing;
  for (const auto& f : c->frames)
    if (f.frame == frame) return f.flags;
  return kFlagMissing;
}

namespace {
double Round6(double v) { return std::round(v * 1e6) / 1e6; }

ojson EvaluationJson(const CameraEvaluation& e) {
  ojson j;
  j["frames"] = e.frames;
  j["iou"] = Round6(e.total.iou());
  j["precision"] = Round6(e.total.precision());
  j["recall"] = Round6(e.total.recall());
  j["min_frame_iou"] = Round6(e.min_frame_iou);
  j["min_frame"] = e.min_frame;
  j["tp"] = e.total.tp;
  j["fp"] = e.total.fp;
  j["fn"] = e.total.fn;
  j["tn"] = e.total.tn;
  return j;
}
}  // namespace

std::string KeyingReport::ToJson() const {
  ojson doc;
  doc["format"] = "hullcap-keying/1";
  doc["session"] = session;
  doc["first_frame"] = first_frame;
  doc["frame_count"] = frame_count;
  doc["cameras"] = ojson::array();
  for (const auto& c : cameras) {
    ojson j;
    j["name"] = c.camera;
    j["mode"] = c.mode;
    j["clean_plate_frames"] = c.clean_plate_frames;
    j["auto_tuned"] = c.auto_tuned;
    j["tuning"] = c.tuning;
    j["settings"] = ojson::parse(c.settings.ToJson());
    j["warnings"] = c.warnings;
    j["flagged_frames"] = c.FlaggedFrames();
    if (c.has_evaluation) j["evaluation"] = EvaluationJson(c.evaluation);
    ojson frames = ojson::array();
    for (const auto& f : c.frames) {
      ojson fj;
      fj["frame"] = f.frame;
      fj["foreground"] = Round6(f.foreground_fraction);
      fj["flags"] = FlagNames(f.flags);
      if (!f.warning.empty()) fj["warning"] = f.warning;
      frames.push_back(fj);
    }
    j["frames"] = frames;
    doc["cameras"].push_back(j);
  }
  return doc.dump(1) + "\n";
}

KeyingReport KeyingReport::FromJson(const std::string& text, const std::string& source) {
  ojson doc;
  try {
    doc = ojson::parse(text);
  } catch (const ojson::exception& e) {
    throw InputError(source + " is not valid JSON (" + e.what() + ")");
  }
  const auto need = [&](const ojson& o, const char* key, const std::string& where) -> const ojson& {
    if (!o.is_object() || !o.contains(key)) throw InputError(source + ": " + where + " has no field '" + key + "'");
    return o[key];
  };
  if (!doc.is_object() || doc.value("format", "") != "hullcap-keying/1")
    throw InputError(source + ": field 'format' must be \"hullcap-keying/1\"");
  KeyingReport r;
  try {
    r.session = doc.value("session", "");
    r.first_frame = need(doc, "first_frame", "the file").get<int>();
    r.frame_count = need(doc, "frame_count", "the file").get<int>();
    const ojson& cams = need(doc, "cameras", "the file");
    if (!cams.is_array()) throw InputError(source + ": field 'cameras' must be an array");
    for (const ojson& cj : cams) {
      CameraKeyingRecord c;
      c.camera = need(cj, "name", "a camera").get<std::string>();
      const std::string where = "camera " + c.camera;
      c.mode = need(cj, "mode", where).get<std::string>();
      c.clean_plate_frames = cj.value("clean_plate_frames", 0);
      c.auto_tuned = cj.value("auto_tuned", false);
      c.tuning = cj.value("tuning", "");
      if (cj.contains("settings")) c.settings = KeyerOptions::FromJson(cj["settings"].dump(), source + ", " + where);
      if (cj.contains("warnings")) c.warnings = cj["warnings"].get<std::vector<std::string>>();
      if (cj.contains("evaluation")) {
        const ojson& e = cj["evaluation"];
        c.has_evaluation = true;
        c.evaluation.frames = e.value("frames", 0);
        c.evaluation.min_frame_iou = e.value("min_frame_iou", 1.0);
        c.evaluation.min_frame = e.value("min_frame", -1);
        c.evaluation.total.tp = e.value("tp", 0LL);
        c.evaluation.total.fp = e.value("fp", 0LL);
        c.evaluation.total.fn = e.value("fn", 0LL);
        c.evaluation.total.tn = e.value("tn", 0LL);
      }
      for (const ojson& fj : need(cj, "frames", where)) {
        KeyedFrameRecord f;
        f.frame = need(fj, "frame", where + " frame").get<int>();
        f.foreground_fraction = fj.value("foreground", 0.0);
        f.warning = fj.value("warning", "");
        for (const ojson& n : need(fj, "flags", where + " frame " + std::to_string(f.frame))) {
          const std::uint32_t bit = ParseFlagName(n.get<std::string>());
          if (!bit)
            throw InputError(source + ": " + where + " frame " + std::to_string(f.frame) + " has unknown flag '" +
                             n.get<std::string>() + "'");
          f.flags |= bit;
        }
        c.frames.push_back(f);
      }
      r.cameras.push_back(std::move(c));
    }
  } catch (const ojson::exception& e) {
    throw InputError(source + ": a field has the wrong type (" + e.what() + ")");
  }
  return r;
}

void SaveKeyingReport(const KeyingReport& report, const std::string& path) {
  WriteFileAtomically(path, report.ToJson());
}

KeyingReport LoadKeyingReport(const std::string& path) { return KeyingReport::FromJson(ReadFile(path), path); }

}  // namespace hullcap::keying
