#include "session/session.h"

#include "common/atomic_file.h"
#include "common/contained_path.h"
#include "common/image_codec.h"
#include "common/image_file.h"
#include "common/input_error.h"
#include "rigs/rig_io.h"
#include "session/session_layout.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <set>
#include <sstream>

namespace hullcap {
namespace fs = std::filesystem;
using ojson = nlohmann::ordered_json;

namespace {
}  // namespace

std::string ToString(SessionKind kind) {
  switch (kind) {
    case SessionKind::kScan: return "scan";
    case SessionKind::kPerformance: return "performance";
    case SessionKind::kCleanPlate: return "clean_plate";
    case SessionKind::kCalibration: return "calibration";
  }
  return "performance";
}

SessionKind ParseSessionKind(const std::string& text, const std::string& source) {
  if (text == "scan") return SessionKind::kScan;
  if (text == "performance") return SessionKind::kPerformance;
  if (text == "clean_plate") return SessionKind::kCleanPlate;
  if (text == "calibration") return SessionKind::kCalibration;
  throw InputError(source + ": field 'kind' is \"" + text +
                   "\"; expected \"scan\", \"performance\", \"clean_plate\" or \"calibration\"");
}

std::string FrameIssue::Describe() const {
  return "camera " + camera + (clean_plate ? ", clean-plate frame " : ", frame ") + std::to_string(index) + ": " +
         problem;
}

std::string SessionCheck::Summary() const {
  std::ostringstream ss;
  ss << frames_present << " of " << frames_expected << " frames present";
  if (!issues.empty()) ss << ", " << issues.size() << " flagged";
  return ss.str();
}

std::string SessionInfoToJson(const SessionInfo& info) {
  ojson doc;
  doc["format"] = "hullcap-session/1";
  doc["kind"] = ToString(info.kind);
  doc["rig"] = info.rig_file;
  doc["fps"] = info.fps;
  doc["frame_count"] = info.frame_count;
  doc["first_frame"] = info.first_frame;
  doc["image_format"] = info.image_format;
  const ojson extra = ojson::parse(info.extra_json.empty() ? "{}" : info.extra_json);
  for (auto it = extra.begin(); it != extra.end(); ++it)
    if (!doc.contains(it.key())) doc[it.key()] = it.value();
  return doc.dump(2) + "\n";
}

SessionInfo ParseSessionInfo(const std::string& text, const std::string& source) {
  ojson doc;
  try {
    doc = ojson::parse(text);
  } catch (const ojson::exception& e) {
    throw InputError(source + " is not valid JSON (" + e.what() + ")");
  }
  if (!doc.is_object()) throw InputError(source + " must hold a JSON object");
  auto need = [&](const char* key) -> const ojson& {
    auto it = doc.find(key);
    if (it == doc.end()) throw InputError(source + ": missing field '" + key + "'");
    return *it;
  };
  const ojson& fmt = need("format");
  if (!fmt.is_string() || fmt.get<std::string>() != "hullcap-session/1")
    throw InputError(source + ": field 'format' must be \"hullcap-session/1\"");
  SessionInfo info;
  const ojson& kind = need("kind");
  if (!kind.is_string()) throw InputError(source + ": field 'kind' must be a string");
  info.kind = ParseSessionKind(kind.get<std::string>(), source);
  const ojson& rig = need("rig");
  if (!rig.is_string() || rig.get<std::string>().empty())
    throw InputError(source + ": field 'rig' must name the rig file");
  info.rig_file = rig.get<std::string>();
  const ojson& fps = need("fps");
  if (!fps.is_number() || !(fps.get<double>() > 0))
    throw InputError(source + ": field 'fps' must be a positive number");
  info.fps = fps.get<double>();
  const ojson& fc = need("frame_count");
  if (!fc.is_number_integer() || fc.get<long long>() < 0)
    throw InputError(source + ": field 'frame_count' must be a non-negative integer");
  info.frame_count = fc.get<int>();
  const ojson& ff = need("first_frame");
  if (!ff.is_number_integer() || ff.get<long long>() < 0)
    throw InputError(source + ": field 'first_frame' must be a non-negative integer");
  info.first_frame = ff.get<int>();
  const ojson& imf = need("image_format");
  if (!imf.is_string() || (imf.get<std::string>() != "png" && imf.get<std::string>() != "jpg"))
    throw InputError(source + ": field 'image_format' must be \"png\" or \"jpg\"");
  info.image_format = imf.get<std::string>();
  ojson extra = ojson::object();
  static const std::set<std::string> known{"format", "kind", "rig", "fps", "frame_count", "first_frame",
                                           "image_format"};
  for (auto it = doc.begin(); it != doc.end(); ++it)
    if (!known.count(it.key())) extra[it.key()] = it.value();
  info.extra_json = extra.dump();
  return info;
}

Session Session::Open(const std::string& dir) {
  Session s;
  s.dir_ = dir;
  const std::string json_path = (fs::path(dir) / "session.json").string();
  if (!fs::is_directory(dir)) throw InputError("session folder '" + dir + "' does not exist");
  if (!fs::exists(json_path)) throw InputError("'" + dir + "' is not a session: it has no session.json");
  s.info_ = ParseSessionInfo(ReadFile(json_path), json_path);
  s.rig_ = LoadRig(ContainedPath(dir, s.info_.rig_file, (fs::path(dir) / "session.json").string() + ", field 'rig'"),
                   &s.notes_);
  // The last frame on disk, over every camera: frame files are named by their index.
  long long last = -1;
  const std::string ext = "." + s.info_.image_format;
  for (const Camera& cam : s.rig_.cameras) {
    std::error_code ec;
    const fs::path folder = SessionLayout(dir).FramesDir(cam.name);
    if (!fs::is_directory(folder, ec)) continue;
    for (const fs::directory_entry& e : fs::directory_iterator(folder, ec)) {
      const std::string name = e.path().filename().string();
      if (name.size() != 6 + ext.size() || name.compare(6, ext.size(), ext) != 0) continue;
      if (!std::all_of(name.begin(), name.begin() + 6, [](char ch) { return ch >= '0' && ch <= '9'; })) continue;
      last = std::max(last, std::stoll(name.substr(0, 6)));
    }
  }
  // A session without frame files at all (its frames removed, only its hulls or tracking kept) is
  // read as it claims: later stages check their own files.
  const long long there = std::max(0LL, last + 1 - s.info_.first_frame);
  if (last >= 0 && s.info_.frame_count > there) {
    s.notes_.push_back(json_path + " claims " + std::to_string(s.info_.frame_count) + " frames from frame " +
                       std::to_string(s.info_.first_frame) + ", but " +
                       "the last frame file is " + std::to_string(last) +
                       ": the session is read as " + std::to_string(there) + " frame(s).");
    s.info_.frame_count = int(there);
  }
  return s;
}

std::string Session::FramePath(int camera, int frame) const {
  return SessionLayout(dir_).FramePath(rig_.cameras.at(camera).name, frame, info_.image_format);
}

std::string Session::CleanPlatePath(int camera, int k) const {
  const SessionLayout layout(dir_);
  const std::string& name = rig_.cameras.at(camera).name;
  // A clean-plate session (`hullcap record --kind clean_plate`, then `record to-session`) is the empty
  // studio filmed: its frames are its plates, unless it has a clean_plate/ folder of its own.
  if (info_.kind == SessionKind::kCleanPlate && !fs::is_directory(layout.CleanPlateDir(name)))
    return layout.FramePath(name, info_.first_frame + k, info_.image_format);
  return layout.CleanPlatePath(name, k, info_.image_format);
}

int Session::CleanPlateCount(int camera) const {
  int k = 0;
  while (fs::exists(CleanPlatePath(camera, k))) ++k;
  return k;
}

cv::Mat Session::ReadImage(const std::string& path, int camera, const std::string& what, std::string* error) const {
  const Camera& cam = rig_.cameras.at(camera);
  auto fail = [&](const std::string& why) {
    if (error) *error = "camera " + cam.name + ", " + what + ": " + why + " (" + path + ")";
    return cv::Mat();
  };
  // The header's size is checked before decoding: a damaged file cannot claim gigabytes.
  ImageRead r = ReadImageFile(path, kDecodeColour, cam.width, cam.height);
  if (!r.ok()) return fail(r.why);
  if (error) error->clear();
  return r.image;
}

cv::Mat Session::ReadFrame(int camera, int frame, std::string* error) const {
  return ReadImage(FramePath(camera, frame), camera, "frame " + std::to_string(frame), error);
}

cv::Mat Session::ReadCleanPlate(int camera, int k, std::string* error) const {
  return ReadImage(CleanPlatePath(camera, k), camera, "clean-plate frame " + std::to_string(k), error);
}

SessionCheck Session::Check(const SessionCheckOptions& options) const {
  SessionCheck check;
  check.frames_expected = rig_.CameraCount() * info_.frame_count;
  for (int c = 0; c < rig_.CameraCount(); ++c) {
    const std::string& name = rig_.cameras[c].name;
    if (info_.frame_count > 0 && !fs::is_directory(SessionLayout(dir_).FramesDir(name)))
      check.warnings.push_back("camera " + name + " has no frames/" + name + " folder");
    for (int f = first_frame(); f < end_frame(); ++f) {
      const std::string path = FramePath(c, f);
      if (!options.decode_images) {
        std::error_code ec;
        const auto size = fs::file_size(path, ec);
        if (ec) {
          check.issues.push_back({name, f, false, "missing"});
        } else if (size == 0) {
          check.issues.push_back({name, f, false, "empty file"});
        } else {
          ++check.frames_present;
        }
        continue;
      }
      std::string err;
      if (ReadFrame(c, f, &err).empty()) {
        const auto pos = err.find(": ");
        check.issues.push_back({name, f, false, pos == std::string::npos ? err : err.substr(pos + 2)});
      } else {
        ++check.frames_present;
      }
    }
    check.clean_plate_counts.push_back(CleanPlateCount(c));
  }
  for (const char* sub : {"frames", "clean_plate"}) {
    const fs::path p = fs::path(dir_) / sub;
    if (!fs::is_directory(p)) continue;
    for (const auto& entry : fs::directory_iterator(p))
      if (entry.is_directory() && rig_.FindCamera(entry.path().filename().string()) < 0)
        check.warnings.push_back(std::string(sub) + "/" + entry.path().filename().string() +
                                 " belongs to no camera of the rig; ignored");
  }
  return check;
}

SessionWriter::SessionWriter(const std::string& dir, const SessionInfo& info, const Rig& rig,
                             const SessionWriterOptions& options)
    : dir_(dir), info_(info), rig_(rig), options_(options) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw InputError("cannot create session folder '" + dir + "': " + ec.message());
  SaveRig(rig_, (fs::path(dir) / info_.rig_file).string());
  WriteFileAtomically((fs::path(dir) / "session.json").string(), SessionInfoToJson(info_));
}

void SessionWriter::WriteImage(const std::string& path, const cv::Mat& bgr) {
  // Out-of-range settings are clamped, as OpenCV's encoders did.
  std::vector<std::uint8_t> bytes;
  try {
    bytes = info_.image_format == "png" ? EncodePng(bgr, std::min(std::max(options_.png_compression, 0), 9))
                                        : EncodeJpeg(bgr, options_.jpeg_quality);
  } catch (const InputError& e) {
    throw InputError("cannot encode image for '" + path + "': " + e.what());
  }
  std::error_code ec;
  fs::create_directories(fs::path(path).parent_path(), ec);
  if (ec) throw InputError("cannot create folder for '" + path + "': " + ec.message());
  WriteFileAtomically(path, bytes.data(), bytes.size(), options_.fsync);
}

void SessionWriter::WriteFrame(int camera, int frame, const cv::Mat& bgr) {
  WriteImage(SessionLayout(dir_).FramePath(rig_.cameras.at(camera).name, frame, info_.image_format), bgr);
}

void SessionWriter::WriteCleanPlate(int camera, int k, const cv::Mat& bgr) {
  WriteImage(SessionLayout(dir_).CleanPlatePath(rig_.cameras.at(camera).name, k, info_.image_format), bgr);
}

void SessionWriter::WriteExtraFile(const std::string& relative_path, const std::string& contents) {
  const fs::path p = fs::path(dir_) / relative_path;
  std::error_code ec;
  fs::create_directories(p.parent_path(), ec);
  if (ec) throw InputError("cannot create folder for '" + p.string() + "': " + ec.message());
  WriteFileAtomically(p.string(), contents);
}

void SessionWriter::Finish() {
  WriteFileAtomically((fs::path(dir_) / "session.json").string(), SessionInfoToJson(info_));
}

}  // namespace hullcap
