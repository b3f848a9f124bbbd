#include "carve/carve_stage.h"

#include "carve/carve_frameset.h"
#include "carve/hull_accuracy.h"
#include "carve/mesh_io.h"
#include "carve/surface_cloud_io.h"
#include "common/atomic_file.h"
#include "common/free_space.h"
#include "common/image_codec.h"
#include "common/image_file.h"
#include "common/input_error.h"
#include "session/session.h"
#include "session/session_layout.h"
#include "session/silhouette_flags.h"

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <tbb/parallel_for.h>

#include <cmath>
#include <filesystem>
#include <optional>

namespace hullcap {

namespace {
namespace fs = std::filesystem;

// Unusable silhouettes listed in the keyer's silhouettes/keying.json ("hullcap-keying/1"): per
// camera ("name"), per frame the reason (KeyerFlagReason). The file is optional (silhouettes from
// elsewhere); the flags that make a silhouette unusable are the session format's kUnusableFlags.
std::map<std::pair<std::string, int>, std::string> ReadKeyingFlags(const std::string& path, const std::string& text) {
  std::map<std::pair<std::string, int>, std::string> flags;
  if (text.empty()) return flags;
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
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
      std::uint32_t bits = 0;
      for (const auto& flag : f["flags"])
        if (flag.is_string()) bits |= ParseFlagName(flag.get<std::string>());
      const std::string warning = f.contains("warning") && f["warning"].is_string() ? f["warning"].get<std::string>() : "";
      const std::string why = KeyerFlagReason(bits, warning);
      if (!why.empty()) flags[{name, f["frame"].get<int>()}] = why;
    }
  }
  return flags;
}

// One camera's entry of a frame in KeyingPerFrame.
std::string KeyingEntry(const std::string& camera, const std::string& flags_json, const std::string& warning) {
  return camera + ":" + flags_json + ":" + warning + "\n";
}

// Per frame, what keying.json says about it (every camera's flags and warning), so that a frame is
// carved again when its keying changed, not whenever keying.json was rewritten (every run of
// `hullcap key` rewrites it). A file that is missing or not JSON enters as a whole.
std::map<int, std::string> KeyingPerFrame(const std::string& text, std::string* whole) {
  std::map<int, std::string> per_frame;
  *whole = "";
  if (text.empty()) return per_frame;
  try {
    const nlohmann::json j = nlohmann::json::parse(text);
    for (const auto& cam : j.at("cameras")) {
      const std::string name = cam.value("name", "");
      for (const auto& f : cam.at("frames"))
        per_frame[f.at("frame").get<int>()] +=
            KeyingEntry(name, f.value("flags", nlohmann::json::array()).dump(), f.value("warning", ""));
    }
  } catch (const std::exception&) {
    per_frame.clear();
    *whole = text;
  }
  return per_frame;
}

// Keeps the figures, releases the bulk.
void ReleaseHull(FrameCarveRecord* rec) {
  rec->result.occupancy.occupied = {};
  rec->result.surface = {};
  rec->result.mesh = {};
}
}  // namespace

CarveStage::CarveStage(std::shared_ptr<const Session> session, const SessionCarveOptions& options, StageIo io)
    : session_(std::move(session)), options_(options), io_(io) {
  if (const std::string e = options.Check(); !e.empty()) throw InputError("carve options: " + e);
  const SessionLayout layout(session_->dir());
  if (io == StageIo::kFiles && !fs::is_directory(layout.SilhouettesDir()))
    throw InputError("session '" + session_->dir() + "' has no silhouettes/ folder: run 'hullcap key' first");
  const int first = options.first_frame >= 0 ? options.first_frame : session_->first_frame();
  if (first < session_->first_frame() || first >= session_->end_frame())
    throw InputError("first frame " + std::to_string(first) + " is outside the session's frames " +
                     std::to_string(session_->first_frame()) + ".." + std::to_string(session_->end_frame() - 1));
  const int end =
      options.frame_count > 0 ? std::min(session_->end_frame(), first + options.frame_count) : session_->end_frame();
  for (int f = first; f < end; ++f) frames_.push_back(f);
  grid_ = VoxelGrid::Over(session_->rig().capture_volume, options.carve.voxel_size);
  options_json_ = CarveOptionsToJson(options);
  out_dir_ = options.out_dir.empty() ? layout.HullsDir() : options.out_dir;
  if (io == StageIo::kMemory) return;
  // keying.json is optional (silhouettes from elsewhere); read once for the flags and the fingerprint.
  const std::string keying_path = layout.KeyingReport();
  const std::string keying_text = fs::exists(keying_path) ? ReadFile(keying_path) : std::string();
  keyer_flags_ = ReadKeyingFlags(keying_path, keying_text);
  keying_per_frame_ = KeyingPerFrame(keying_text, &keying_whole_);
  // At least a square metre of surface per frame, 12 bytes a surface voxel (a body has about two).
  const double v = options.carve.voxel_size;
  RequireFreeSpace(out_dir_, std::uintmax_t(double(end - first) * 12.0 / (v * v)),
                   "the hulls of " + std::to_string(end - first) + " frames");
  std::error_code ec;
  fs::create_directories(out_dir_, ec);
  if (ec) throw InputError("cannot create hull folder '" + out_dir_ + "': " + ec.message());
}

std::string CarveStage::base_dir() const { return session_->dir(); }
std::string CarveStage::records_dir() const { return FrameRecordsDir(out_dir_); }

std::string CarveStage::SilhouettePath(int camera, int frame) const {
  return SessionLayout(session_->dir()).SilhouettePath(session_->rig().cameras.at(std::size_t(camera)).name, frame);
}
std::string CarveStage::TruthPath(int frame) const { return SessionLayout(session_->dir()).TruthOccupancyPath(frame); }

FrameInputs CarveStage::Inputs(int frame) const {
  FrameInputs in;
  in.Value("options", options_json_);
  in.File(SessionLayout(session_->dir()).In(session_->info().rig_file));
  const auto k = keying_per_frame_.find(frame);  // the keyer's flags of this frame
  in.Value("keying", keying_whole_.empty() ? (k == keying_per_frame_.end() ? std::string("none") : k->second) : keying_whole_);
  for (int c = 0; c < session_->rig().CameraCount(); ++c) in.File(SilhouettePath(c, frame));
  in.File(TruthPath(frame));
  return in;
}

FrameInputs CarveStage::Inputs(int frame, const std::vector<KeyerVerdict>& keying) const {
  std::string entries;
  for (const KeyerVerdict& k : keying)
    entries += KeyingEntry(k.camera, nlohmann::json(FlagNames(k.flags)).dump(), k.warning);
  FrameInputs in = Inputs(frame);
  for (FrameInputs::Item& item : in.items)
    if (!item.file && item.name == "keying") item.value = entries.empty() ? std::string("none") : entries;
  return in;
}

SilhouetteSet CarveStage::ReadSilhouettes(int frame) const {
  return ReadSilhouettesFlagged(frame, [&](const std::string& camera) {
    const auto flag = keyer_flags_.find({camera, frame});
    return flag == keyer_flags_.end() ? std::string() : flag->second;
  });
}

SilhouetteSet CarveStage::ReadSilhouettes(int frame, const std::vector<KeyerVerdict>& keying) const {
  std::map<std::string, std::string> reasons;
  for (const KeyerVerdict& k : keying)
    if (std::string why = KeyerFlagReason(k.flags, k.warning); !why.empty()) reasons[k.camera] = std::move(why);
  return ReadSilhouettesFlagged(frame, [&](const std::string& camera) {
    const auto r = reasons.find(camera);
    return r == reasons.end() ? std::string() : r->second;
  });
}

SilhouetteSet CarveStage::ReadSilhouettesFlagged(int frame,
                                                 const std::function<std::string(const std::string&)>& reason) const {
  const Rig& rig = session_->rig();
  const int n = rig.CameraCount();
  SilhouetteSet s;
  s.frame = frame;
  s.masks.resize(std::size_t(n));
  s.unknown.resize(std::size_t(n));
  tbb::parallel_for(0, n, [&](int c) {
    const Camera& cam = rig.cameras[std::size_t(c)];
    std::string& why = s.unknown[std::size_t(c)];
    why = reason(cam.name);
    if (!why.empty()) return;
    const std::string path = SilhouettePath(c, frame);
    if (!fs::exists(path)) {
      why = "missing";
      return;
    }
    ImageRead ir = ReadImageFile(path, kDecodeUnchanged, cam.width, cam.height);
    if (!ir.ok()) {
      why = ir.status == ImageReadStatus::kWrongSize ? ir.why : "unreadable or truncated";
      return;
    }
    cv::Mat m = std::move(ir.image);
    if (m.depth() != CV_8U) {
      why = "not an 8-bit image";
      return;
    }
    if (m.channels() == 3) cv::cvtColor(m, m, cv::COLOR_BGR2GRAY);
    else if (m.channels() == 4) cv::cvtColor(m, m, cv::COLOR_BGRA2GRAY);
    if (m.cols != cam.width || m.rows != cam.height) {
      why = "wrong size " + std::to_string(m.cols) + "x" + std::to_string(m.rows);
      return;
    }
    s.masks[std::size_t(c)] = m;
  });
  return s;
}

FrameCarveRecord CarveStage::Carve(const SilhouetteSet& silhouettes, const OccupancyGrid* truth) const {
  const Rig& rig = session_->rig();
  const std::size_t n = rig.cameras.size();
  if (silhouettes.masks.size() != n || silhouettes.unknown.size() != n)
    throw InputError("carve frame " + std::to_string(silhouettes.frame) + ": " + std::to_string(silhouettes.masks.size()) +
                     " silhouettes for a rig of " + std::to_string(n) + " cameras");
  FrameCarveRecord rec;
  rec.frame = silhouettes.frame;
  std::vector<cv::Mat> masks(n);
  for (std::size_t c = 0; c < n; ++c) {
    if (!silhouettes.unknown[c].empty()) rec.unknown_cameras.push_back({rig.cameras[c].name, silhouettes.unknown[c]});
    else masks[c] = silhouettes.masks[c];
  }
  rec.result = CarveFrameset(rig, masks, options_.carve);
  for (const UnknownCamera& u : rec.unknown_cameras)
    for (std::string& w : rec.result.warnings)
      if (w.find("camera " + u.camera + " ") == 0) w = "camera " + u.camera + " silhouette " + u.why + ": treated as unknown";
  rec.flagged = rec.result.flagged() || !rec.unknown_cameras.empty();
  if (truth && truth->grid.dims == grid_.dims && std::abs(truth->grid.voxel_size - grid_.voxel_size) < 1e-9)
    rec.truth = CompareToTruth(rec.result.occupancy, *truth);
  return rec;
}

std::vector<std::string> CarveStage::WriteHull(FrameCarveRecord* rec) const {
  const HullFiles hulls(out_dir_);
  const int frame = rec->frame;
  std::vector<std::string> files;
  if (options_.write_occupancy) SaveOccupancy(rec->result.occupancy, hulls.Occupancy(frame)), files.push_back(hulls.Occupancy(frame));
  if (options_.write_surface && rec->result.surface.size())
    SaveSurfaceCloud(rec->result.surface, hulls.Surface(frame)), files.push_back(hulls.Surface(frame));
  if (options_.write_ply && !rec->result.mesh.empty())
    SaveMesh(rec->result.mesh, hulls.Mesh(frame, "ply")), files.push_back(hulls.Mesh(frame, "ply"));
  if (options_.write_obj && !rec->result.mesh.empty())
    SaveMesh(rec->result.mesh, hulls.Mesh(frame, "obj")), files.push_back(hulls.Mesh(frame, "obj"));
  return files;
}

FrameOutcome CarveStage::Run(int frame) const {
  FrameCarveRecord rec;
  return RunFrame(frame, &rec);
}

FrameOutcome CarveStage::RunFrame(int frame, FrameCarveRecord* kept) const {
  if (io_ != StageIo::kFiles) throw InputError("the carve stage was built for frames in memory; it writes no files");
  return RunOn(ReadSilhouettes(frame), kept);
}

FrameOutcome CarveStage::RunOn(const SilhouetteSet& silhouettes, FrameCarveRecord* kept, SurfaceCloud* surface) const {
  if (io_ != StageIo::kFiles) throw InputError("the carve stage was built for frames in memory; it writes no files");
  const int frame = silhouettes.frame;
  std::optional<OccupancyGrid> truth;
  if (const std::string t = TruthPath(frame); fs::exists(t)) truth = LoadOccupancy(t);
  FrameCarveRecord rec = Carve(silhouettes, truth ? &*truth : nullptr);
  FrameOutcome outcome;
  for (const std::string& f : WriteHull(&rec)) outcome.outputs.push_back(OutputPath(session_->dir(), f));
  outcome.record_json = FrameCarveRecordJson(rec);
  if (surface) *surface = std::move(rec.result.surface);
  ReleaseHull(&rec);
  if (rec.flagged) {
    outcome.status = FrameStatus::kFlagged;
    std::string why = rec.result.reason;
    for (const UnknownCamera& u : rec.unknown_cameras) why += (why.empty() ? "" : "; ") + u.camera + " silhouette " + u.why;
    outcome.message = "carve frame " + std::to_string(frame) + ": " + why;
  }
  *kept = std::move(rec);
  return outcome;
}

void CarveStage::WriteIndex(const std::vector<std::string>& entries, int frames_carved, int frames_flagged,
                            bool complete) const {
  WriteCarveIndexFile(HullFiles(out_dir_).Index(), session_->dir(), options_, grid_, entries, frames_carved,
                      frames_flagged, complete);
}

void CarveStage::Finish(const std::vector<FrameRecord>& records) {
  std::vector<std::string> entries;
  result_ = SessionCarveResult();
  result_.out_dir = out_dir_;
  for (const FrameRecord& r : records) {
    if (r.status != FrameStatus::kOk && r.status != FrameStatus::kFlagged) continue;
    entries.push_back(r.record_json);
    result_.records.push_back(FrameCarveRecordFromJson(r.record_json, "carve frame " + std::to_string(r.frame)));
    ++result_.frames;
    result_.flagged += r.status == FrameStatus::kFlagged;
  }
  WriteFileAtomically(HullFiles(out_dir_).Options(), options_json_);
  WriteIndex(entries, result_.frames, result_.flagged, result_.frames == int(records.size()));
}

}  // namespace hullcap
