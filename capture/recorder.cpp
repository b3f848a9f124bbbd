#include "capture/recorder.h"

#include "capture/rig_cameras.h"
#include "common/free_space.h"
#include "common/input_error.h"
#include "rigs/rig_io.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <thread>

namespace hullcap::capture {
using ojson = nlohmann::ordered_json;

const char* RecordStatusName(RecordStatus s) {
  switch (s) {
    case RecordStatus::kComplete: return "complete";
    case RecordStatus::kStopped: return "stopped";
    case RecordStatus::kDiskFull: return "disk full";
    case RecordStatus::kIoError: return "write error";
    case RecordStatus::kNoFrames: return "no frames";
    case RecordStatus::kCameraLost: return "camera lost";
  }
  return "complete";
}

const char* CameraLostPolicyName(CameraLostPolicy p) { return p == CameraLostPolicy::kStop ? "stop" : "continue"; }

bool ParseCameraLostPolicy(const std::string& name, CameraLostPolicy* out) {
  if (name == "continue") *out = CameraLostPolicy::kContinue;
  else if (name == "stop") *out = CameraLostPolicy::kStop;
  else return false;
  return true;
}

std::string RecordOptions::Check() const {
  if (out_dir.empty()) return "out_dir must name the recording folder to create";
  if (rig.cameras.empty()) return "the rig has no cameras";
  if (seconds < 0) return "seconds must not be negative";
  if (max_framesets < 0) return "max_framesets must not be negative";
  if (!(camera_lost_timeout_s > 0)) return "camera_lost_timeout_s must be positive";
  if (seconds == 0 && max_framesets == 0 && last_seq < 0 && !stop)
    return "give seconds, max_framesets, last_seq or a stop flag (it would never stop)";
  std::string p = profile.Check();
  if (!p.empty()) return "profile: " + p;
  p = profile.CheckAgainstRig(rig);
  if (!p.empty()) return p;
  p = writer.Check();
  if (!p.empty()) return "writer: " + p;
  if (simulated) {
    p = simulation.Check();
    if (!p.empty()) return p;
  }
  return "";
}

std::string RecordResult::Summary() const {
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "%s: %llu framesets written in %.1f s (%.1f MB/s); complete %llu, incomplete %llu, dropped %llu; "
                "fps %.2f..%.2f",
                RecordStatusName(status), (unsigned long long)framesets_written, seconds, megabytes_per_s,
                (unsigned long long)stats.framesets.complete,
                (unsigned long long)(stats.framesets.incomplete_kept + stats.framesets.incomplete_dropped),
                (unsigned long long)stats.dropped_framesets(), stats.min_fps(), stats.max_fps());
  std::string s = buf;
  if (!message.empty()) s += "\n" + message;
  return s;
}

namespace {
// The live hook's mailbox: the latest frameset's raw data, copied into buffers allocated once.
class LiveTap {
 public:
  LiveTap(const std::vector<RecordingCamera>& cams, PixelFormat format, Demosaic demosaic, LiveFramesetHook hook)
      : cams_(cams), format_(format), demosaic_(demosaic), hook_(std::move(hook)) {
    raw_.resize(cams.size());
    present_.assign(cams.size(), false);
    for (std::size_t c = 0; c < cams.size(); ++c) raw_[c].resize(cams[c].PayloadBytes());
    live_.images.resize(cams.size());
    for (const RecordingCamera& c : cams) live_.cameras.push_back(c.name);
  }

  // Synchronous: convert and call now.
  void CallNow(const FramesetView& v) {
    Convert(v);
    hook_(live_);
    ++given_;
  }

  void Start() {
    thread_ = std::thread([this] { Loop(); });
  }

  // Asynchronous: copy into the mailbox unless the hook is still busy.
  void Offer(const FramesetView& v) {
    std::unique_lock<std::mutex> lock(mutex_);
    if (busy_) {
      ++skipped_;
      return;
    }
    seq_ = v.seq;
    ts_ = v.timestamp_ns;
    for (std::size_t c = 0; c < v.frames.size(); ++c) {
      present_[c] = v.frames[c].state == SlotState::kFilled;
      if (present_[c]) std::memcpy(raw_[c].data(), v.frames[c].data, raw_[c].size());
    }
    busy_ = true;
    lock.unlock();
    cv_.notify_one();
  }

  void Finish() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      done_ = true;
    }
    cv_.notify_one();
    if (thread_.joinable()) thread_.join();
  }

  std::uint64_t given() const { return given_; }
  std::uint64_t skipped() const { return skipped_; }

 private:
  void Convert(const FramesetView& v) {
    live_.seq = v.seq;
    live_.timestamp_ns = v.timestamp_ns;
    for (std::size_t c = 0; c < v.frames.size(); ++c) {
      if (v.frames[c].state != SlotState::kFilled) {
        live_.images[c].release();
        continue;
      }
      RawToBgr(v.frames[c].data, cams_[c].width, cams_[c].height, format_, live_.images[c], demosaic_);
    }
  }

  void Loop() {
    for (;;) {
      std::unique_lock<std::mutex> lock(mutex_);
      cv_.wait(lock, [&] { return busy_ || done_; });
      if (!busy_ && done_) return;
      lock.unlock();
      live_.seq = seq_;
      live_.timestamp_ns = ts_;
      for (std::size_t c = 0; c < raw_.size(); ++c) {
        if (!present_[c]) {
          live_.images[c].release();
          continue;
        }
        RawToBgr(raw_[c].data(), cams_[c].width, cams_[c].height, format_, live_.images[c], demosaic_);
      }
      try {
        hook_(live_);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "live frameset hook failed: %s\n", e.what());
      }
      ++given_;
      lock.lock();
      busy_ = false;
    }
  }

  std::vector<RecordingCamera> cams_;
  PixelFormat format_;
  Demosaic demosaic_;
  LiveFramesetHook hook_;
  std::vector<std::vector<std::uint8_t>> raw_;
  std::vector<bool> present_;
  std::int64_t seq_ = 0;
  std::uint64_t ts_ = 0;
  LiveFrameset live_;
  std::mutex mutex_;
  std::condition_variable cv_;
  bool busy_ = false;
  bool done_ = false;
  std::thread thread_;
  std::atomic<std::uint64_t> given_{0};
  std::atomic<std::uint64_t> skipped_{0};
};
}  // namespace

RecordResult Record(const RecordOptions& options) {
  const std::string problem = options.Check();
  if (!problem.empty()) throw InputError("record: " + problem);
  ValidateRig(options.rig, "rig '" + options.rig.name + "'");
  {
    // The raw frames of what is planned (without a limit: the first ten seconds); a disk that fills
    // up later still ends the recording cleanly (RecordingWriter), this refuses before it starts.
    double frameset_bytes = 0;
    for (const Camera& c : options.rig.cameras)
      frameset_bytes += double(FrameBytes(c.width, c.height, options.profile.pixel_format));
    const double fps = options.profile.frame_rate > 0 ? options.profile.frame_rate : 30.0;
    double framesets = options.seconds > 0 ? options.seconds * fps : 1e18;
    if (options.max_framesets > 0) framesets = std::min(framesets, double(options.max_framesets));
    if (options.last_seq >= 0) framesets = std::min(framesets, double(options.last_seq + 1));
    if (framesets > 1e17) framesets = 10 * fps;
    RequireFreeSpace(options.out_dir, std::uintmax_t(framesets * frameset_bytes),
                     "a recording of " + std::to_string(std::llround(framesets)) + " framesets");
  }

  // The priority is raised before any thread is created: the camera array's threads inherit it.
  RigCamerasOptions co;
  co.rig = options.rig;
  co.profile = options.profile;
  co.simulated = options.simulated;
  co.simulation = options.simulation;
  co.priority = options.priority;
  co.discovery_timeout_s = options.discovery_timeout_s;
  co.camera_lost_timeout_s = options.camera_lost_timeout_s;
  const bool stop_on_loss = options.on_camera_lost == CameraLostPolicy::kStop;
  co.after_loss = stop_on_loss ? "the recording stops here; everything recorded before is intact"
                               : "the recording continues without it, its frames flagged missing";
  co.notice = options.notice;
  std::atomic<bool> camera_lost{false};
  std::function<void()> wake_recorder;  // set once the wait below exists
  std::mutex wake_mutex;
  co.on_camera_lost = [&](const CameraLoss&) {
    camera_lost = true;
    std::lock_guard<std::mutex> lock(wake_mutex);
    if (wake_recorder) wake_recorder();
  };
  RigCameras cameras(co);
  CameraArray& array = cameras.array();

  RecordResult result;
  result.dir = options.out_dir;
  result.configuration = array.configuration();
  result.devices = array.DeviceLines();
  result.priority_note = cameras.priority_note();

  std::vector<RecordingCamera> rcams;
  for (const Camera& c : options.rig.cameras) rcams.push_back({c.name, c.serial, c.width, c.height, array.pixel_format()});
  RecordingInfo info;
  // Cameras round their frame period (the fake cameras to whole microseconds): keep the rate
  // asked for unless the cameras run measurably differently.
  info.fps = std::abs(array.frame_rate() - options.profile.frame_rate) < 1e-3 * options.profile.frame_rate
                 ? options.profile.frame_rate
                 : array.frame_rate();
  info.source = options.simulated ? "simulated" : "devices";
  info.grouping = array.grouped_by_trigger() ? "trigger" : "timestamp";
  info.kind = options.kind;
  ojson extra;
  extra["capture_profile"] = "capture_profile.json";
  extra["configuration"] = "configuration.json";
  extra["devices"] = result.devices;
  extra["frame_offset"] = options.frame_offset;
  info.extra_json = extra.dump();
  ojson config = ojson::array();
  for (const FeatureReport& r : result.configuration)
    config.push_back({{"camera", r.camera},
                      {"serial", r.serial},
                      {"feature", r.feature},
                      {"requested", r.requested},
                      {"applied", r.applied},
                      {"note", r.note},
                      {"ok", r.ok}});
  RecordingWriter writer(options.out_dir, options.rig, rcams, info, options.writer,
                         {{"capture_profile.json", CaptureProfileToJson(options.profile)},
                          {"configuration.json", config.dump(2) + "\n"}});

  std::unique_ptr<LiveTap> tap;
  if (options.live_hook) {
    tap = std::make_unique<LiveTap>(rcams, array.pixel_format(), options.demosaic, options.live_hook);
    if (!options.live_hook_every_frameset) tap->Start();
  }

  std::mutex done_mutex;
  std::condition_variable done_cv;
  bool done = false;
  bool have_first = false;
  std::int64_t first_seq = 0, last_seq = -1;
  std::uint64_t not_written = 0;
  FramesetToWrite out;
  out.frames.resize(rcams.size());
  auto finish_now = [&] {
    {
      std::lock_guard<std::mutex> lock(done_mutex);
      done = true;
    }
    done_cv.notify_all();
  };
  if (stop_on_loss) {
    std::lock_guard<std::mutex> lock(wake_mutex);
    wake_recorder = finish_now;
  }

  // Runs on the delivery thread: the only user of the writer while streaming.
  auto sink = [&](const FramesetView& v) {
    if (!have_first) {
      have_first = true;
      first_seq = v.seq;
    }
    if (writer.status() != WriteStatus::kOk ||
        (options.max_framesets > 0 && v.seq >= first_seq + options.max_framesets) ||
        (options.last_seq >= 0 && v.seq > options.last_seq)) {
      ++not_written;
      finish_now();
      return;
    }
    out.seq = v.seq;
    out.timestamp_ns = v.timestamp_ns;
    out.spread_ns = v.spread_ns;
    for (std::size_t c = 0; c < v.frames.size(); ++c) {
      const FrameView& f = v.frames[c];
      out.frames[c] = {f.state, f.data, f.camera_timestamp_ns, f.system_timestamp_ns, f.frame_id};
    }
    if (writer.Write(out) != WriteStatus::kOk) {
      ++not_written;
      finish_now();
      return;
    }
    last_seq = v.seq;
    if (tap) {
      if (options.live_hook_every_frameset) tap->CallNow(v);
      else tap->Offer(v);
    }
    if ((options.max_framesets > 0 && v.seq >= first_seq + options.max_framesets - 1) ||
        (options.last_seq >= 0 && v.seq >= options.last_seq))
      finish_now();
  };

  array.Start(sink);
  const auto t0 = std::chrono::steady_clock::now();  // the time limit counts from streaming
  auto next_progress = t0 + std::chrono::seconds(1);
  for (;;) {
    std::unique_lock<std::mutex> lock(done_mutex);
    done_cv.wait_for(lock, std::chrono::milliseconds(50));
    if (done) break;
    lock.unlock();
    const auto now = std::chrono::steady_clock::now();
    if (options.stop && options.stop->load()) break;
    if (options.seconds > 0 && now - t0 >= std::chrono::duration<double>(options.seconds)) break;
    if (options.progress && now >= next_progress) {
      CaptureStats s = array.Stats();
      s.framesets.written = writer.framesets_written();
      options.progress(s);
      next_progress += std::chrono::seconds(1);
    }
  }
  const bool stopped_early = options.stop && options.stop->load();
  array.Stop();
  {
    std::lock_guard<std::mutex> lock(wake_mutex);
    wake_recorder = nullptr;
  }
  if (tap) tap->Finish();

  result.stats = cameras.Stats();
  result.stats.framesets.written = writer.framesets_written();
  result.stats.framesets.not_written = not_written;
  result.framesets_written = writer.framesets_written();
  result.bytes_written = writer.bytes_written();
  result.first_seq = first_seq;
  result.last_seq = last_seq;
  result.seconds = result.stats.seconds;
  result.megabytes_per_s = result.seconds > 0 ? double(result.bytes_written) / 1e6 / result.seconds : 0;
  if (tap) {
    result.live_framesets = tap->given();
    result.live_skipped = tap->skipped();
  }
  // Frames after a limit (seconds or framesets) are not losses: only count what the writer refused.
  if (writer.status() == WriteStatus::kOk) result.stats.framesets.not_written = 0;

  if (writer.status() == WriteStatus::kDiskFull) {
    result.status = RecordStatus::kDiskFull;
    result.message = writer.error();
  } else if (writer.status() == WriteStatus::kIoError) {
    result.status = RecordStatus::kIoError;
    result.message = writer.error();
  } else if (result.framesets_written == 0) {
    result.status = RecordStatus::kNoFrames;
    result.message = "no frameset was recorded: the cameras delivered no frames (check triggering and the network)";
  } else if (stop_on_loss && camera_lost) {
    result.status = RecordStatus::kCameraLost;
  } else if (stopped_early) {
    result.status = RecordStatus::kStopped;
  }
  for (const CameraLoss& l : result.stats.lost) result.message += (result.message.empty() ? "" : "; ") + l.Sentence();
  if (!array.sink_error().empty()) result.message += (result.message.empty() ? "" : "; ") + array.sink_error();

  ojson stats = ojson::parse(result.stats.ToJson());
  stats["status"] = RecordStatusName(result.status);
  stats["message"] = result.message;
  stats["framesets_written"] = result.framesets_written;
  stats["bytes_written"] = result.bytes_written;
  stats["megabytes_per_s"] = result.megabytes_per_s;
  stats["first_seq"] = result.first_seq;
  stats["last_seq"] = result.last_seq;
  stats["on_camera_lost"] = CameraLostPolicyName(options.on_camera_lost);
  const bool clean = result.status == RecordStatus::kComplete || result.status == RecordStatus::kStopped;
  writer.Finish(stats.dump(2), clean ? "complete" : RecordStatusName(result.status));
  if (!writer.error().empty() && result.message.find(writer.error()) == std::string::npos)
    result.message += (result.message.empty() ? "" : "; ") + writer.error();
  return result;
}

}  // namespace hullcap::capture
