#include "capture/recording_reader.h"

#include "capture/crc32c.h"
#include "common/atomic_file.h"
#include "common/contained_path.h"
#include "common/input_error.h"
#include "rigs/rig_io.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <sstream>

namespace hullcap::capture {
namespace fs = std::filesystem;
using ojson = nlohmann::ordered_json;

struct Recording::Files {
  std::vector<int> fds;
  ~Files() {
    for (int fd : fds)
      if (fd >= 0) ::close(fd);
  }
};

std::string RecordingIssue::Describe() const { return problem; }

std::string RecordingCheckResult::Summary() const {
  std::ostringstream ss;
  ss << framesets << " framesets (" << complete << " complete), " << frames_verified << " of " << frames
     << " frames verified";
  if (!issues.empty()) ss << ", " << issues.size() << " problems";
  for (const std::string& n : notes) ss << "\n" << n;
  return ss.str();
}

namespace {
bool PreadAll(int fd, void* data, std::size_t size, off_t offset) {
  char* p = static_cast<char*>(data);
  while (size > 0) {
    const ssize_t r = ::pread(fd, p, size, offset);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) return false;
    p += r;
    size -= std::size_t(r);
    offset += r;
  }
  return true;
}

template <typename T>
T Field(const ojson& doc, const char* key, const std::string& source) {
  if (!doc.contains(key)) throw InputError(source + ": field '" + key + "' is missing");
  try {
    return doc.at(key).get<T>();
  } catch (const ojson::exception&) {
    throw InputError(source + ": field '" + key + "' has the wrong type");
  }
}
}  // namespace

Recording Recording::Open(const std::string& dir) {
  Recording r;
  r.dir_ = dir;
  const std::string info_path = (fs::path(dir) / "recording.json").string();
  std::error_code ec;
  if (!fs::exists(info_path, ec)) throw InputError("'" + dir + "' is not a recording (no recording.json)");
  r.info_json_ = ReadFile(info_path);
  ojson doc;
  try {
    doc = ojson::parse(r.info_json_);
  } catch (const ojson::exception& e) {
    throw InputError(info_path + " is not valid JSON (" + e.what() + ")");
  }
  if (!doc.is_object() || !doc.contains("format") || doc.at("format") != "hullcap-recording/1")
    throw InputError(info_path + ": field 'format' must be \"hullcap-recording/1\"");
  r.fps_ = Field<double>(doc, "fps", info_path);
  if (!(r.fps_ > 0)) throw InputError(info_path + ": field 'fps' must be positive");
  r.state_ = doc.value("state", std::string("recording"));
  r.source_ = doc.value("source", std::string("devices"));
  r.kind_ = doc.value("kind", std::string("performance"));
  if (doc.contains("frame_offset") && !doc.at("frame_offset").is_number_integer())
    throw InputError(info_path + ": field 'frame_offset' must be an integer");
  r.frame_offset_ = doc.value("frame_offset", std::int64_t(0));
  r.rig_ = LoadRig((fs::path(dir) / Field<std::string>(doc, "rig", info_path)).string());
  const ojson cams = doc.contains("cameras") ? doc.at("cameras") : ojson();
  if (!cams.is_array() || cams.empty()) throw InputError(info_path + ": field 'cameras' must be a non-empty array");
  r.files_ = std::make_shared<Files>();
  for (std::size_t i = 0; i < cams.size(); ++i) {
    const std::string where = info_path + ": cameras[" + std::to_string(i) + "]";
    RecordingCamera c;
    c.name = Field<std::string>(cams[i], "name", where);
    c.serial = cams[i].value("serial", std::string());
    c.width = Field<int>(cams[i], "width", where);
    c.height = Field<int>(cams[i], "height", where);
    const std::string pf = Field<std::string>(cams[i], "pixel_format", where);
    if (!ParsePixelFormat(pf, &c.format))
      throw InputError(where + ": field 'pixel_format' is \"" + pf + "\"; expected one of " + PixelFormatList());
    if (c.width <= 0 || c.height <= 0) throw InputError(where + ": width and height must be positive");
    const std::string file = ContainedPath(dir, Field<std::string>(cams[i], "file", where), where + ", field 'file'");
    const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) throw InputError("cannot open camera " + c.name + "'s file '" + file + "': " + std::strerror(errno));
    r.files_->fds.push_back(fd);
    RawFileHeader h{};
    if (!PreadAll(fd, &h, sizeof h, 0) || std::memcmp(h.magic, "HCRAW01", 8) != 0 ||
        h.crc != Crc32c(&h, offsetof(RawFileHeader, crc)))
      throw InputError("camera " + c.name + ": '" + file + "' has no valid raw-file header");
    if (int(h.width) != c.width || int(h.height) != c.height || h.pfnc != PfncCode(c.format) ||
        h.payload_bytes != c.PayloadBytes() || h.record_bytes != RecordBytes(c.PayloadBytes()))
      throw InputError("camera " + c.name + ": '" + file + "' does not match recording.json (size or pixel format)");
    r.record_bytes_.push_back(h.record_bytes);
    r.cameras_.push_back(c);
  }

  // The index: every entry up to the first incomplete or corrupt one.
  const std::string index_path = (fs::path(dir) / doc.value("index", std::string("index.bin"))).string();
  std::string index;
  try {
    index = ReadFile(index_path);
  } catch (const InputError&) {
    throw InputError("the recording '" + dir + "' has no index file '" + index_path + "'");
  }
  IndexHeader ih{};
  if (index.size() < sizeof ih) throw InputError(index_path + " is shorter than its header");
  std::memcpy(&ih, index.data(), sizeof ih);
  const std::size_t n = r.cameras_.size();
  if (std::memcmp(ih.magic, "HCIDX01", 8) != 0 || ih.crc != Crc32c(&ih, offsetof(IndexHeader, crc)) ||
      ih.camera_count != n || ih.entry_bytes != IndexEntryBytes(int(n)))
    throw InputError(index_path + " has no valid header for " + std::to_string(n) + " cameras");
  const std::size_t eb = ih.entry_bytes;
  std::size_t pos = kIndexHeaderBytes;
  while (pos + eb <= index.size()) {
    const char* e = index.data() + pos;
    IndexEntryHead head;
    IndexEntryTail tail;
    std::memcpy(&head, e, sizeof head);
    std::memcpy(&tail, e + eb - sizeof tail, sizeof tail);
    const std::size_t ordinal = r.framesets_.size();
    if (head.magic != kIndexMagic || head.camera_count != n || tail.ordinal != ordinal ||
        tail.crc != Crc32c(e, eb - sizeof(std::uint32_t))) {
      r.tail_note_ = index_path + ": entry " + std::to_string(ordinal) +
                     " is damaged; it and anything after it are ignored";
      break;
    }
    RecordingFrameset fs;
    fs.seq = head.seq;
    fs.timestamp_ns = head.timestamp_ns;
    fs.spread_ns = head.spread_ns;
    for (std::size_t c = 0; c < n; ++c) {
      IndexEntrySlot slot;
      std::memcpy(&slot, e + sizeof head + c * sizeof slot, sizeof slot);
      fs.record.push_back(slot.record);
      fs.state.push_back(slot.state <= 2 ? SlotState(slot.state) : SlotState::kMissing);
    }
    r.framesets_.push_back(std::move(fs));
    pos += eb;
  }
  if (r.tail_note_.empty() && pos < index.size())
    r.tail_note_ = index_path + " ends with a partial entry (" + std::to_string(index.size() - pos) +
                   " bytes, a frameset in flight when the recorder stopped); ignored";
  return r;
}

int Recording::CameraIndex(const std::string& name) const {
  for (std::size_t i = 0; i < cameras_.size(); ++i)
    if (cameras_[i].name == name) return int(i);
  return -1;
}

std::string Recording::StatsJson() const {
  const std::string p = (fs::path(dir_) / "stats.json").string();
  std::error_code ec;
  if (!fs::exists(p, ec)) return "";
  return ReadFile(p);
}

std::vector<std::string> Recording::LostCameras() const {
  // A stats.json that cannot be read says nothing (it is only the recorder's report).
  std::vector<std::string> out;
  try {
    const std::string stats = StatsJson();
    if (stats.empty()) return out;
    const nlohmann::json doc = nlohmann::json::parse(stats);
    if (doc.is_object() && doc.contains("lost_cameras") && doc["lost_cameras"].is_array())
      for (const auto& l : doc["lost_cameras"])
        if (l.is_object() && l.contains("message") && l["message"].is_string()) out.push_back(l["message"].get<std::string>());
  } catch (const std::exception&) {
  }
  return out;
}

bool Recording::ReadRaw(int frameset, int camera, std::vector<std::uint8_t>* raw, RecordedFrameInfo* info,
                        std::string* error) const {
  auto fail = [&](const std::string& why) {
    if (error)
      *error = "camera " + cameras_.at(std::size_t(camera)).name + ", frameset " + std::to_string(frameset) + ": " + why;
    return false;
  };
  if (frameset < 0 || frameset >= FramesetCount() || camera < 0 || camera >= int(cameras_.size())) {
    if (error) *error = "frameset " + std::to_string(frameset) + " / camera " + std::to_string(camera) + " out of range";
    return false;
  }
  const RecordingFrameset& fs = framesets_[std::size_t(frameset)];
  if (fs.state[std::size_t(camera)] != SlotState::kFilled || fs.record[std::size_t(camera)] == kNoRecord)
    return fail(std::string("no frame recorded (") + SlotStateName(fs.state[std::size_t(camera)]) + ")");
  const RecordingCamera& cam = cameras_[std::size_t(camera)];
  const int fd = files_->fds[std::size_t(camera)];
  const off_t off = off_t(kRawFileHeaderBytes + std::size_t(fs.record[std::size_t(camera)]) * record_bytes_[std::size_t(camera)]);
  RecordHeader h{};
  if (!PreadAll(fd, &h, sizeof h, off)) return fail("record truncated (file ends early)");
  if (h.magic != kRecordMagic || h.header_crc != Crc32c(&h, offsetof(RecordHeader, header_crc)))
    return fail("record header damaged");
  if (h.seq != fs.seq || h.payload_bytes != cam.PayloadBytes() || h.pfnc != PfncCode(cam.format))
    return fail("record does not belong to this frameset");
  raw->resize(h.payload_bytes);
  if (!PreadAll(fd, raw->data(), raw->size(), off + off_t(sizeof h))) return fail("record truncated (file ends early)");
  if (Crc32c(raw->data(), raw->size()) != h.payload_crc) return fail("image data fails its checksum");
  if (info) {
    info->seq = h.seq;
    info->camera_timestamp_ns = h.camera_timestamp_ns;
    info->system_timestamp_ns = h.system_timestamp_ns;
    info->frame_id = h.frame_id;
  }
  return true;
}

bool Recording::ReadBgr(int frameset, int camera, cv::Mat* bgr, std::string* error, Demosaic method) const {
  thread_local std::vector<std::uint8_t> raw;
  if (!ReadRaw(frameset, camera, &raw, nullptr, error)) return false;
  const RecordingCamera& cam = cameras_[std::size_t(camera)];
  RawToBgr(raw.data(), cam.width, cam.height, cam.format, *bgr, method);
  return true;
}

RecordingCheckResult Recording::Check() const {
  RecordingCheckResult r;
  r.framesets = FramesetCount();
  std::vector<std::uint8_t> raw;
  for (int i = 0; i < FramesetCount(); ++i) {
    const RecordingFrameset& fs = framesets_[std::size_t(i)];
    if (fs.Complete()) ++r.complete;
    for (int c = 0; c < int(cameras_.size()); ++c) {
      if (fs.state[std::size_t(c)] != SlotState::kFilled) continue;
      ++r.frames;
      std::string err;
      if (ReadRaw(i, c, &raw, nullptr, &err)) ++r.frames_verified;
      else r.issues.push_back({i, cameras_[std::size_t(c)].name, err});
    }
  }
  r.notes = LostCameras();
  for (int c = 0; c < int(cameras_.size()) && !r.notes.empty(); ++c) {
    int missing = 0, from = -1;
    for (int i = 0; i < FramesetCount(); ++i)
      if (framesets_[std::size_t(i)].state[std::size_t(c)] == SlotState::kMissing) {
        ++missing;
        if (from < 0) from = i;
      }
    if (missing > 0)
      r.notes.push_back("camera " + cameras_[std::size_t(c)].name + " is missing from " + std::to_string(missing) + " of " +
                        std::to_string(FramesetCount()) + " framesets (the first at index " + std::to_string(from) + ")");
  }
  return r;
}

}  // namespace hullcap::capture
