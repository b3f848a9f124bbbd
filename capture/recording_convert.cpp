#include "capture/recording_convert.h"

#include "common/free_space.h"
#include "common/atomic_file.h"
#include "common/input_error.h"

#include <nlohmann/json.hpp>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <mutex>
#include <sstream>

namespace hullcap::capture {
namespace fs = std::filesystem;
using ojson = nlohmann::ordered_json;

std::string SessionExportOptions::Check() const {
  if (session_dir.empty()) return "session_dir must name the session folder to create";
  if (writer.png_compression < 0 || writer.png_compression > 9) return "writer.png_compression must be in 0..9";
  if (first_frameset < 0) return "first_frameset must not be negative";
  if (frameset_count < -1) return "frameset_count must be -1 (all) or a count";
  return "";
}

std::string SessionExportResult::Summary() const {
  std::ostringstream ss;
  ss << "session " << session_dir << ": " << frame_count << " frames from " << framesets << " framesets, "
     << frames_written << " images written, " << frames_missing << " missing";
  if (!flagged.empty()) ss << " (" << flagged.size() << " framesets flagged)";
  return ss.str();
}

std::string RecordingImportOptions::Check() const {
  if (recording_dir.empty()) return "recording_dir must name the recording folder to create";
  return writer.Check();
}

std::string RecordingImportResult::Summary() const {
  std::ostringstream ss;
  ss << "recording " << recording_dir << ": " << framesets << " framesets, " << frames_written << " frames, "
     << frames_missing << " missing";
  return ss.str();
}

SessionExportResult ExportSession(const Recording& rec, const SessionExportOptions& options) {
  const std::string problem = options.Check();
  if (!problem.empty()) throw InputError("export: " + problem);
  const Rig& rig = rec.rig();
  std::vector<int> rig_index;  // recording camera -> rig camera
  for (const RecordingCamera& c : rec.cameras()) {
    const int r = rig.FindCamera(c.name);
    if (r < 0) throw InputError("recording '" + rec.dir() + "': camera " + c.name + " is not in its rig.json");
    if (rig.cameras[std::size_t(r)].width != c.width || rig.cameras[std::size_t(r)].height != c.height)
      throw InputError("recording '" + rec.dir() + "': camera " + c.name + " records " + std::to_string(c.width) + "x" +
                       std::to_string(c.height) + " but the rig says " + std::to_string(rig.cameras[std::size_t(r)].width) +
                       "x" + std::to_string(rig.cameras[std::size_t(r)].height));
    rig_index.push_back(r);
  }

  SessionExportResult result;
  result.session_dir = options.session_dir;
  const int begin = std::min(options.first_frameset, rec.FramesetCount());
  const int end = options.frameset_count < 0 ? rec.FramesetCount()
                                             : std::min(rec.FramesetCount(), begin + options.frameset_count);
  result.framesets = end - begin;
  const std::int64_t first = end > begin ? rec.Frameset(begin).seq : 0;
  const std::int64_t last = end > begin ? rec.Frameset(end - 1).seq : -1;
  result.first_seq = first;
  result.frame_count = int(last - first + 1);

  // Session frame index = frameset seq (+ the recording's frame offset, for a played-back session),
  // so the frames of a simulated performance keep the indices of their ground truth.
  const std::int64_t offset = rec.frame_offset();
  if (first + offset < 0) throw InputError("recording '" + rec.dir() + "': its frames would get negative indices");
  result.first_frame = int(first + offset);
  {
    double pixels = 0;
    for (const RecordingCamera& c : rec.cameras()) pixels += double(c.width) * c.height;
    RequireFreeSpace(options.session_dir, std::uintmax_t(pixels * result.framesets * kMinPngFrameBytesPerPixel),
                     "the frames of " + std::to_string(result.framesets) + " framesets as images");
  }
  SessionInfo info;
  info.kind = ParseSessionKind(options.kind.empty() ? rec.kind() : options.kind, "export kind");
  info.fps = rec.fps();
  info.frame_count = 0;
  info.first_frame = result.first_frame;
  info.image_format = "png";
  SessionWriter writer(options.session_dir, info, rig, options.writer);
  for (const Camera& c : rig.cameras) {
    std::error_code ec;
    fs::create_directories(fs::path(options.session_dir) / "frames" / c.name, ec);
  }

  std::mutex mutex;
  std::atomic<int> written{0};
  ojson incomplete = ojson::array();
  std::int64_t previous = first - 1;
  const int ncam = int(rec.cameras().size());
  for (int i = begin; i < end; ++i) {
    const RecordingFrameset& f = rec.Frameset(i);
    const int frame = int(f.seq + offset);
    if (f.seq > previous + 1) {
      result.frames_missing += int(f.seq - previous - 1) * ncam;
      result.flagged.push_back("frames " + std::to_string(previous + 1 + offset) + ".." +
                               std::to_string(f.seq - 1 + offset) + ": no frameset recorded (all cameras missing)");
      incomplete.push_back({{"frames", {previous + 1 + offset, f.seq - 1 + offset}}, {"missing", "all"}});
    }
    previous = f.seq;
    std::vector<std::string> missing(static_cast<std::size_t>(ncam));
    tbb::parallel_for(0, ncam, [&](int c) {
      if (f.state[std::size_t(c)] != SlotState::kFilled) {
        missing[std::size_t(c)] = SlotStateName(f.state[std::size_t(c)]);
        return;
      }
      cv::Mat bgr;
      std::string err;
      if (!rec.ReadBgr(i, c, &bgr, &err, options.demosaic)) {
        missing[std::size_t(c)] = err;
        return;
      }
      writer.WriteFrame(rig_index[std::size_t(c)], frame, bgr);
      ++written;
    });
    ojson miss = ojson::array();
    std::string sentence;
    for (int c = 0; c < ncam; ++c) {
      if (missing[std::size_t(c)].empty()) continue;
      ++result.frames_missing;
      miss.push_back({{"camera", rec.cameras()[std::size_t(c)].name}, {"problem", missing[std::size_t(c)]}});
      sentence += (sentence.empty() ? "" : ", ") + rec.cameras()[std::size_t(c)].name + " (" + missing[std::size_t(c)] + ")";
    }
    if (!miss.empty()) {
      std::lock_guard<std::mutex> lock(mutex);
      incomplete.push_back({{"frame", frame}, {"seq", f.seq}, {"missing", miss}});
      result.flagged.push_back("frame " + std::to_string(frame) + ": missing " + sentence);
    }
    if (options.progress) options.progress(i - begin + 1, end - begin);
  }
  result.frames_written = written;

  ojson capture;
  capture["recording"] = fs::absolute(rec.dir()).string();
  capture["recording_state"] = rec.state();
  capture["source"] = rec.source();
  capture["pixel_format"] = rec.cameras().empty() ? "" : PixelFormatName(rec.cameras()[0].format);
  capture["demosaic"] = DemosaicName(options.demosaic);
  capture["first_seq"] = first;
  capture["frame_offset"] = offset;
  capture["framesets"] = result.framesets;
  capture["frames_missing"] = result.frames_missing;
  capture["incomplete"] = incomplete;
  if (!rec.tail_note().empty()) capture["tail_note"] = rec.tail_note();
  const std::string stats = rec.StatsJson();
  if (!stats.empty()) {
    try {
      capture["stats"] = ojson::parse(stats);
    } catch (const ojson::exception&) {
      capture["stats"] = "unreadable";
    }
  }
  ojson extra;
  extra["capture"] = capture;
  writer.SetExtraJson(extra.dump());
  writer.SetFrameCount(std::max(0, result.frame_count));
  writer.Finish();
  // Temporaries of an earlier conversion that was killed while writing a frame.
  for (const Camera& c : rig.cameras) RemoveLeftoverTemporaries((fs::path(options.session_dir) / "frames" / c.name).string());
  RemoveLeftoverTemporaries(options.session_dir);
  return result;
}

RecordingImportResult ImportSession(const std::string& session_dir, const RecordingImportOptions& options) {
  const std::string problem = options.Check();
  if (!problem.empty()) throw InputError("import: " + problem);
  const Session session = Session::Open(session_dir);
  const Rig& rig = session.rig();
  std::vector<RecordingCamera> cams;
  for (const Camera& c : rig.cameras) {
    if (IsBayer(options.format) && (c.width % 2 || c.height % 2))
      throw InputError("camera " + c.name + ": a Bayer pixel format needs an even image size");
    cams.push_back({c.name, c.serial, c.width, c.height, options.format});
  }
  RecordingInfo info;
  info.fps = session.info().fps;
  info.source = "session";
  info.grouping = "trigger";
  info.kind = ToString(session.info().kind);
  ojson extra;
  extra["imported_from"] = fs::absolute(session_dir).string();
  info.extra_json = extra.dump();
  RecordingWriter writer(options.recording_dir, rig, cams, info, options.writer);

  RecordingImportResult result;
  result.recording_dir = options.recording_dir;
  const double period_ns = 1e9 / session.info().fps;
  const int ncam = rig.CameraCount();
  std::vector<std::vector<std::uint8_t>> raw(static_cast<std::size_t>(ncam));
  for (int c = 0; c < ncam; ++c) raw[std::size_t(c)].resize(cams[std::size_t(c)].PayloadBytes());
  FramesetToWrite out;
  out.frames.resize(std::size_t(ncam));
  const int total = session.end_frame() - session.first_frame();
  for (int frame = session.first_frame(); frame < session.end_frame(); ++frame) {
    out.seq = frame;
    out.timestamp_ns = std::uint64_t(double(frame - session.first_frame()) * period_ns);
    out.spread_ns = 0;
    std::atomic<int> present{0};
    tbb::parallel_for(0, ncam, [&](int c) {
      FrameToWrite& fw = out.frames[std::size_t(c)];
      const cv::Mat bgr = session.ReadFrame(c, frame);
      if (bgr.empty()) {
        fw = FrameToWrite{};
        return;
      }
      BgrToRaw(bgr, options.format, raw[std::size_t(c)].data());
      fw = {SlotState::kFilled, raw[std::size_t(c)].data(), out.timestamp_ns, out.timestamp_ns, std::uint64_t(frame)};
      ++present;
    });
    result.frames_written += present;
    result.frames_missing += ncam - present;
    if (writer.Write(out) != WriteStatus::kOk) throw InputError(writer.error());
    ++result.framesets;
    if (options.progress) options.progress(frame - session.first_frame() + 1, total);
  }
  writer.Finish("", "complete");
  return result;
}

}  // namespace hullcap::capture
