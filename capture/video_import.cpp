#include "capture/video_import.h"

#include "capture/keying/keyer_options.h"
#include "capture/video_file.h"
#include "common/free_space.h"
#include "common/input_error.h"
#include "session/session_layout.h"

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>
#include <mutex>
#include <set>
#include <sstream>

namespace hullcap::capture {
namespace fs = std::filesystem;
using ojson = nlohmann::ordered_json;

namespace {

std::string Fixed(double v, int decimals) {
  char b[48];
  std::snprintf(b, sizeof b, "%.*f", decimals, v);
  return b;
}

std::string SizeText(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

std::string FourCcText(double fourcc) {
  const int v = int(fourcc);
  if (v <= 0) return "";
  std::string s;
  for (int i = 0; i < 4; ++i) {
    const char c = char((v >> (8 * i)) & 0xff);
    if (c < 32 || c > 126) return "";
    s += c;
  }
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s;
}

// Decoded frames in the session's form: 8-bit, three channels, BGR. OpenCV's FFmpeg backend already
// converts YUV and grey streams to BGR; a backend that hands over grey, BGRA or 16-bit frames is
// converted here. (A session never holds Bayer data: that exists only in raw recordings.)
cv::Mat ToSessionBgr(const cv::Mat& frame) {
  cv::Mat eight = frame;
  if (frame.depth() == CV_16U) frame.convertTo(eight, CV_8U, 1.0 / 256.0);
  if (eight.depth() != CV_8U) return {};
  cv::Mat bgr;
  if (eight.channels() == 3) {
    bgr = eight;
  } else if (eight.channels() == 1) {
    cv::cvtColor(eight, bgr, cv::COLOR_GRAY2BGR);
  } else if (eight.channels() == 4) {
    cv::cvtColor(eight, bgr, cv::COLOR_BGRA2BGR);
  } else {
    return {};
  }
  return bgr.isContinuous() ? bgr : bgr.clone();
}

// One camera's video, read forward. Each decoded frame is placed at a video frame index: its order
// in the stream, or later when the frame's timestamp says frames were skipped (the decoder drops a
// packet it cannot decode, which would otherwise shift every later frame of that camera).
class VideoReader {
 public:
  VideoReader(std::string camera, std::string file) : camera_(std::move(camera)), file_(std::move(file)) {}

  // A file that is not there is a mistake in the command (throws InputError); one that FFmpeg cannot
  // open is a camera without frames (unreadable(): every frame flagged), like a camera that died.
  void Open() {
    std::error_code ec;
    if (!fs::exists(file_, ec))
      throw InputError("camera " + camera_ + ": the video '" + file_ + "' does not exist");
    cap_ = NewVideoFileReader();  // throws InputError when the video module cannot be loaded
    std::string why;
    const bool opened = cap_->Open(file_, &why);
    if (!why.empty()) why = " (" + why + ")";
    if (!opened) {
      unreadable_ = "camera " + camera_ + ": the video '" + file_ +
                    "' cannot be opened by FFmpeg (not a video, an unsupported codec, or a damaged file: an MP4 or MOV "
                    "cut before its end has lost its index)" + why;
      ended_ = true;
      return;
    }
    width_ = cap_->Width();
    height_ = cap_->Height();
    fps_ = cap_->Fps();
    if (!(fps_ > 0 && fps_ < 1000)) fps_ = 0;
    const double count = cap_->FrameCount();
    declared_ = count > 0 && count < 1e8 ? int(std::lround(count)) : 0;
    codec_ = FourCcText(cap_->FourCc());
  }

  enum class Got { kFrame, kMissing, kEnded };

  // The frame at video index `v` (calls in ascending order). kMissing: the stream skipped it.
  Got Get(int v, cv::Mat* bgr) {
    for (;;) {
      if (have_buffer_) {
        if (buffer_index_ == v) {
          have_buffer_ = false;
          *bgr = buffer_;
          return Got::kFrame;
        }
        if (buffer_index_ > v) return Got::kMissing;
        have_buffer_ = false;
      }
      if (ended_) return Got::kEnded;
      if (!cap_->Grab()) {
        ended_ = true;
        return Got::kEnded;
      }
      ++decoded_;
      int index = next_;
      const double ms = cap_->PositionMs();
      if (ms >= 0 && fps_ > 0) {
        // Counted from the first frame's stamp: a stream may start at a non-zero time (edit lists,
        // audio priming), which is no missing frame.
        long long stamped = std::llround(ms * fps_ / 1000.0);
        if (decoded_ == 1) stamp_base_ = stamped;
        stamped -= stamp_base_;
        // Later than its order: frames were dropped. Earlier (or no timestamp, as for the frames
        // flushed at the end of some H.264 streams): keep the order.
        if (stamped > index && stamped < index + 100000) {
          skipped_ += int(stamped - index);
          index = int(stamped);
        }
      }
      next_ = index + 1;
      last_index_ = index;
      if (index < v) continue;  // before the wanted frame: not converted
      cv::Mat raw;
      const bool ok = cap_->Retrieve(&raw);
      buffer_index_ = index;
      have_buffer_ = true;
      buffer_ = ok ? ToSessionBgr(raw) : cv::Mat();
      if (buffer_.empty()) {
        have_buffer_ = false;
        ++undecodable_;
        if (index == v) return Got::kMissing;
        continue;
      }
    }
  }

  const std::string& unreadable() const { return unreadable_; }  // "" when the video opened
  const std::string& camera() const { return camera_; }
  const std::string& file() const { return file_; }
  int width() const { return width_; }
  int height() const { return height_; }
  double fps() const { return fps_; }
  int declared() const { return declared_; }
  const std::string& codec() const { return codec_; }
  bool ended() const { return ended_; }
  int decoded() const { return decoded_; }       // frames the stream delivered
  int last_index() const { return last_index_; } // video index of the last one (-1: none)
  int skipped() const { return skipped_; }
  int undecodable() const { return undecodable_; }
  // The container promised more frames than the stream had: the file was cut or damaged.
  bool Truncated() const { return ended_ && declared_ > 0 && last_index_ + 1 + 1 < declared_; }

 private:
  std::string camera_, file_, unreadable_;
  std::unique_ptr<VideoFileReader> cap_;
  int width_ = 0, height_ = 0, declared_ = 0;
  double fps_ = 0;
  std::string codec_;
  int next_ = 0, decoded_ = 0, last_index_ = -1, skipped_ = 0, undecodable_ = 0;
  bool ended_ = false, have_buffer_ = false;
  int buffer_index_ = -1;
  long long stamp_base_ = 0;
  cv::Mat buffer_;
};

std::vector<std::string> SortedVideoFiles(const std::string& dir) {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.is_regular_file() && IsVideoFileName(e.path().string())) out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  return out;
}

std::string ListNames(const std::vector<std::string>& files) {
  std::string s;
  for (std::size_t i = 0; i < files.size() && i < 20; ++i) s += (i ? ", " : "") + fs::path(files[i]).filename().string();
  if (files.size() > 20) s += ", ...";
  return s.empty() ? "none" : s;
}

// Per camera, session frames without an image, merged into runs of the same problem.
struct MissingRun {
  int first = 0, last = 0;
  std::string problem;
};
void AddMissing(std::vector<MissingRun>* runs, int frame, const std::string& problem) {
  if (!runs->empty() && runs->back().last + 1 == frame && runs->back().problem == problem) {
    runs->back().last = frame;
    return;
  }
  runs->push_back({frame, frame, problem});
}

// The video frame index where each camera's mean brightness jumps most (the flash).
int FindFlash(VideoReader& reader, const FlashSyncOptions& o, double fps) {
  const int limit = std::max(2, int(std::ceil(o.search_seconds * fps)));
  std::vector<double> brightness;
  cv::Mat bgr, small;
  for (int v = 0; v < limit; ++v) {
    const VideoReader::Got got = reader.Get(v, &bgr);
    if (got == VideoReader::Got::kEnded) break;
    if (got != VideoReader::Got::kFrame) {
      brightness.push_back(brightness.empty() ? 0.0 : brightness.back());
      continue;
    }
    cv::resize(bgr, small, cv::Size(std::max(1, bgr.cols / 8), std::max(1, bgr.rows / 8)), 0, 0, cv::INTER_AREA);
    const cv::Scalar m = cv::mean(small);
    brightness.push_back((m[0] + m[1] + m[2]) / 3.0);
  }
  if (brightness.size() < 2)
    throw InputError("flash sync: camera " + reader.camera() + "'s video '" + reader.file() + "' has fewer than 2 frames");
  std::vector<double> change;
  int best = 1;
  for (std::size_t i = 1; i < brightness.size(); ++i) {
    change.push_back(std::abs(brightness[i] - brightness[i - 1]));
    if (brightness[i] - brightness[i - 1] > brightness[std::size_t(best)] - brightness[std::size_t(best) - 1]) best = int(i);
  }
  std::vector<double> sorted = change;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const double median = sorted[sorted.size() / 2];
  const double jump = brightness[std::size_t(best)] - brightness[std::size_t(best) - 1];
  if (jump < o.min_jump || jump < o.min_contrast * median)
    throw InputError("flash sync: no flash in the first " + std::to_string(brightness.size()) + " frames of camera " +
                     reader.camera() + "'s video '" + reader.file() + "': its largest brightness rise is " +
                     Fixed(jump, 1) + " levels (a flash needs at least " + Fixed(o.min_jump, 1) + " and " +
                     Fixed(o.min_contrast, 1) + " times the median change, " + Fixed(median, 2) +
                     "); give --offset per camera instead");
  return best;
}

}  // namespace

bool IsVideoFileName(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  static const std::set<std::string> kExt = {".mp4", ".mov", ".m4v", ".mkv", ".avi", ".webm", ".mts", ".m2ts",
                                             ".ts",  ".mpg", ".mpeg", ".wmv", ".flv", ".mxf", ".y4m", ".nut"};
  return kExt.count(ext) > 0;
}

VideoFrameRange ParseVideoFrameRange(const std::string& text, const std::string& what) {
  VideoFrameRange r;
  r.given = true;
  const std::size_t colon = text.find(':');
  int end = -1;
  try {
    std::size_t used = 0;
    const std::string a = text.substr(0, colon);
    r.first = std::stoi(a, &used);
    if (used != a.size()) throw std::invalid_argument("");
    if (colon != std::string::npos && colon + 1 < text.size()) {
      const std::string b = text.substr(colon + 1);
      end = std::stoi(b, &used);
      if (used != b.size()) throw std::invalid_argument("");
    }
  } catch (const std::exception&) {
    throw InputError(what + " must look like A:B (video frames A up to, not including, B, e.g. 30:330; A: to the end), not '" +
                     text + "'");
  }
  if (r.first < 0) throw InputError(what + ": the first frame must not be negative ('" + text + "')");
  if (colon == std::string::npos) {
    r.count = 1;  // "A": that one frame
  } else if (end >= 0) {
    if (end <= r.first)
      throw InputError(what + ": the end frame must come after the first (A:B takes frames A to B-1), not '" + text + "'");
    r.count = end - r.first;
  }
  return r;
}

void ParseVideoOffset(const std::string& text, std::map<std::string, int>* offsets, const std::string& what) {
  const std::size_t eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 >= text.size())
    throw InputError(what + " must look like camera=frames (e.g. cam03=2 or cam03=-1), not '" + text + "'");
  try {
    std::size_t used = 0;
    const std::string n = text.substr(eq + 1);
    const int v = std::stoi(n, &used);
    if (used != n.size()) throw std::invalid_argument("");
    (*offsets)[text.substr(0, eq)] = v;
  } catch (const std::exception&) {
    throw InputError(what + ": '" + text.substr(eq + 1) + "' is not a whole number of frames ('" + text + "')");
  }
}

std::string VideoImportOptions::Check() const {
  if (out_dir.empty()) return "out_dir must name the session folder to create";
  if (videos.empty() && videos_dir.empty()) return "give the videos (one per camera) or videos_dir (a folder of them)";
  if (!videos.empty() && !videos_dir.empty()) return "give either the videos or videos_dir, not both";
  if (kind != "performance" && kind != "scan" && kind != "clean_plate")
    return "kind must be performance, scan or clean_plate, not '" + kind + "'";
  if (frames.first < 0) return "frames.first must not be negative";
  if (frames.count == 0 || frames.count < -1) return "frames.count must be positive or -1 (to the end)";
  if (number_from < -1) return "number_from must be -1 (the video's frame numbers) or a frame index";
  if (fps < 0 || fps > 1000) return "fps must be 0 (the video's) or a rate up to 1000";
  const bool range = plate_from_s >= 0 || plate_to_s >= 0;
  if (range && !plate_videos_dir.empty()) return "give either a clean-plate time range or plate_videos_dir, not both";
  if (range && (plate_from_s < 0 || plate_to_s <= plate_from_s))
    return "the clean-plate range needs plate_from_s >= 0 and plate_to_s > plate_from_s (seconds)";
  if (max_plate_frames < 1) return "max_plate_frames must be at least 1";
  if (min_plate_frames < 0) return "min_plate_frames must not be negative (0 = the keyer's minimum)";
  if (min_plate_frames > max_plate_frames) return "min_plate_frames must not exceed max_plate_frames";
  if (sync == VideoSync::kFlash && (flash.search_seconds <= 0 || flash.min_jump <= 0 || flash.min_contrast < 0))
    return "flash: search_seconds and min_jump must be positive, min_contrast not negative";
  if (writer.png_compression < 0 || writer.png_compression > 9) return "writer.png_compression must be in 0..9";
  return "";
}

std::string VideoImportResult::Summary() const {
  std::ostringstream ss;
  ss << "session " << session_dir << ": " << frame_count << " frames (" << first_frame << ".."
     << first_frame + frame_count - 1 << ") at " << Fixed(fps, 3) << " fps from " << cameras.size() << " videos, "
     << frames_written << " images written, " << frames_flagged << " flagged";
  int plates = cameras.empty() ? 0 : cameras[0].plate_frames;
  for (const VideoCameraImport& c : cameras) plates = std::min(plates, c.plate_frames);
  ss << ", " << plates << " clean-plate frames per camera (" << Fixed(seconds, 1) << " s)";
  return ss.str();
}

std::vector<std::string> MatchVideosToCameras(const Rig& rig, const std::vector<std::string>& videos,
                                              const std::string& dir, const std::string& what) {
  const int n = rig.CameraCount();
  std::vector<std::string> out(static_cast<std::size_t>(n));
  if (!dir.empty()) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) throw InputError(what + ": '" + dir + "' is not a folder");
    const std::vector<std::string> files = SortedVideoFiles(dir);
    for (int c = 0; c < n; ++c) {
      const std::string& name = rig.cameras[std::size_t(c)].name;
      for (const std::string& f : files)
        if (fs::path(f).stem().string() == name) {
          if (!out[std::size_t(c)].empty())
            throw InputError(what + ": camera " + name + " has two videos in '" + dir + "': " +
                             fs::path(out[std::size_t(c)]).filename().string() + " and " + fs::path(f).filename().string());
          out[std::size_t(c)] = f;
        }
      if (out[std::size_t(c)].empty())
        throw InputError(what + ": camera " + name + " has no video in '" + dir + "' (a file named " + name +
                         ".mp4, .mkv, .avi, ...; videos there: " + ListNames(files) + ")");
    }
    return out;
  }
  // Every file named after a camera: by name; otherwise one per camera in rig order.
  bool by_name = true;
  for (const std::string& v : videos)
    if (rig.FindCamera(fs::path(v).stem().string()) < 0) by_name = false;
  if (by_name) {
    for (const std::string& v : videos) {
      const int c = rig.FindCamera(fs::path(v).stem().string());
      if (!out[std::size_t(c)].empty())
        throw InputError(what + ": camera " + rig.cameras[std::size_t(c)].name + " is given two videos: " +
                         out[std::size_t(c)] + " and " + v);
      out[std::size_t(c)] = v;
    }
    for (int c = 0; c < n; ++c)
      if (out[std::size_t(c)].empty())
        throw InputError(what + ": camera " + rig.cameras[std::size_t(c)].name + " has no video (the " +
                         std::to_string(videos.size()) + " videos given are named after the rig's other cameras)");
    return out;
  }
  if (int(videos.size()) != n)
    throw InputError(what + ": the rig has " + std::to_string(n) + " cameras but " + std::to_string(videos.size()) +
                     " videos were given (give one per camera in the rig's order, or name each file after its camera)");
  return videos;
}

VideoImportResult ImportVideos(const Rig& rig, const VideoImportOptions& options) {
  if (const std::string problem = options.Check(); !problem.empty()) throw InputError("import-video: " + problem);
  const auto t0 = std::chrono::steady_clock::now();
  const int ncam = rig.CameraCount();
  if (ncam == 0) throw InputError("import-video: the rig has no cameras");
  for (const auto& [name, offset] : options.offsets)
    if (rig.FindCamera(name) < 0)
      throw InputError("import-video: --offset names camera '" + name + "', which the rig does not have");
  const std::vector<std::string> files = MatchVideosToCameras(rig, options.videos, options.videos_dir, "import-video");
  const int min_plates = options.min_plate_frames > 0 ? options.min_plate_frames
                                                      : keying::StatisticalOptions{}.min_clean_plates;

  // Open every video and check its size before a single frame is decoded.
  auto open_all = [&](const std::vector<std::string>& paths) {
    std::vector<std::unique_ptr<VideoReader>> readers;
    for (int c = 0; c < ncam; ++c) {
      const Camera& cam = rig.cameras[std::size_t(c)];
      auto r = std::make_unique<VideoReader>(cam.name, paths[std::size_t(c)]);
      r->Open();
      if (r->unreadable().empty() && (r->width() != cam.width || r->height() != cam.height))
        throw InputError("camera " + cam.name + ": the video '" + r->file() + "' is " + SizeText(r->width(), r->height()) +
                         " but the rig's camera is " + SizeText(cam.width, cam.height) +
                         " (a video must be the calibrated image size: no scaling or cropping)");
      readers.push_back(std::move(r));
    }
    return readers;
  };
  std::vector<std::unique_ptr<VideoReader>> probe = open_all(files);
  int reference = -1;  // the first camera whose video opened: its frame rate is the session's
  for (int c = 0; c < ncam && reference < 0; ++c)
    if (probe[std::size_t(c)]->unreadable().empty()) reference = c;
  if (reference < 0) throw InputError("import-video: no video can be opened: " + probe[0]->unreadable() + " (and every other)");
  const std::string ref_camera = probe[std::size_t(reference)]->camera(), ref_file = probe[std::size_t(reference)]->file();
  const double ref_fps = probe[std::size_t(reference)]->fps();

  VideoImportResult result;
  result.session_dir = options.out_dir;
  result.fps = options.fps > 0 ? options.fps : ref_fps;
  if (!(result.fps > 0))
    throw InputError("import-video: the video '" + ref_file + "' states no frame rate; give --fps");
  for (const auto& r : probe) {
    if (!r->unreadable().empty()) result.warnings.push_back(r->unreadable() + ": every frame of the camera is flagged");
    if (r->fps() > 0 && std::abs(r->fps() - ref_fps) > 1e-3 * ref_fps)
      result.warnings.push_back("camera " + r->camera() + "'s video '" + r->file() + "' runs at " + Fixed(r->fps(), 3) +
                                " fps, camera " + ref_camera + "'s at " + Fixed(ref_fps, 3) +
                                " fps: frames are synchronised by index, check the offsets");
  }

  // Offsets: flash sync first, explicit ones win.
  std::vector<int> offset(static_cast<std::size_t>(ncam), 0);
  std::vector<int> flash(static_cast<std::size_t>(ncam), -1);
  if (options.sync == VideoSync::kFlash) {
    std::vector<std::string> errors(static_cast<std::size_t>(ncam));
    tbb::parallel_for(0, ncam, [&](int c) {
      if (!probe[std::size_t(c)]->unreadable().empty()) return;  // no frames: no flash, all flagged
      try {
        flash[std::size_t(c)] = FindFlash(*probe[std::size_t(c)], options.flash, result.fps);
      } catch (const InputError& e) {
        errors[std::size_t(c)] = e.what();
      }
    });
    for (const std::string& e : errors)
      if (!e.empty()) throw InputError(e);
    int earliest = std::numeric_limits<int>::max();
    for (int f : flash)
      if (f >= 0) earliest = std::min(earliest, f);
    for (int c = 0; c < ncam; ++c)
      if (flash[std::size_t(c)] >= 0) offset[std::size_t(c)] = flash[std::size_t(c)] - earliest;
    probe = open_all(files);  // the flash search read them
  }
  for (int c = 0; c < ncam; ++c) {
    auto it = options.offsets.find(rig.cameras[std::size_t(c)].name);
    if (it != options.offsets.end()) offset[std::size_t(c)] = it->second;
  }

  // The take and the clean-plate frames, in reference video frames (before offsets).
  // Frame k is shown at k / fps; [from, to) holds the frames shown then (a thousandth of a frame of
  // slack for times typed with few decimals).
  const bool plate_range = options.plate_from_s >= 0;
  int plate_first = 0, plate_end = 0;
  if (plate_range) {
    plate_first = int(std::ceil(options.plate_from_s * result.fps - 1e-3));
    plate_end = int(std::ceil(options.plate_to_s * result.fps - 1e-3));
    if (plate_end - plate_first < min_plates)
      throw InputError("import-video: the clean-plate range " + Fixed(options.plate_from_s, 3) + "-" +
                       Fixed(options.plate_to_s, 3) + " s holds " + std::to_string(plate_end - plate_first) +
                       " frames at " + Fixed(result.fps, 3) + " fps; the keyer's statistical clean plate needs at least " +
                       std::to_string(min_plates) + ": widen --plate-from/--plate-to");
  }
  int first = options.frames.first;
  int count = options.frames.count;
  if (!options.frames.given && plate_range) {
    // Without --frames the take is what is not the clean plate: after it when the empty studio was
    // filmed first, else before it.
    if (plate_first == 0) {
      first = plate_end;
      count = -1;
    } else {
      first = 0;
      count = plate_first;
    }
  }
  if (plate_range && first < plate_end && (count < 0 || first + count > plate_first))
    throw InputError("import-video: the take (video frames " + std::to_string(first) + ".." +
                     (count < 0 ? std::string("end") : std::to_string(first + count - 1)) +
                     ") overlaps the clean-plate range (frames " + std::to_string(plate_first) + ".." +
                     std::to_string(plate_end - 1) + "); the empty studio must not be part of the take");
  std::vector<std::string> plate_files;
  if (!options.plate_videos_dir.empty()) {
    plate_files = MatchVideosToCameras(rig, {}, options.plate_videos_dir, "import-video --plate-videos");
  }

  // The output folder: fresh, so that no stale frame of an earlier import survives.
  {
    std::error_code ec;
    if (fs::exists(options.out_dir, ec) && !fs::is_empty(options.out_dir, ec)) {
      if (!options.overwrite)
        throw InputError("import-video: the folder '" + options.out_dir +
                         "' is not empty; choose another --out or pass --overwrite");
      if (!fs::exists(fs::path(options.out_dir) / "session.json"))
        throw InputError("import-video: '" + options.out_dir + "' is not empty and holds no session.json; refusing to delete it");
      fs::remove_all(options.out_dir, ec);
      if (ec) throw InputError("import-video: cannot clear '" + options.out_dir + "': " + ec.message());
    }
  }

  // Free disk for what will at least be written.
  {
    double pixels = 0;
    for (const Camera& c : rig.cameras) pixels += double(c.width) * c.height;
    int frames = count;
    if (frames < 0) {
      frames = 0;
      for (int c = 0; c < ncam; ++c) frames = std::max(frames, probe[std::size_t(c)]->declared() - offset[std::size_t(c)] - first);
    }
    const int plates = (plate_range || !plate_files.empty()) ? std::min(options.max_plate_frames, std::max(min_plates, plate_end - plate_first)) : 0;
    RequireFreeSpace(options.out_dir, std::uintmax_t(pixels * (frames + plates) * kMinPngFrameBytesPerPixel),
                     "the frames of " + std::to_string(frames) + " framesets from videos as images");
  }

  SessionInfo info;
  info.kind = ParseSessionKind(options.kind, "import-video kind");
  info.fps = result.fps;
  info.first_frame = options.number_from >= 0 ? options.number_from : first;
  info.frame_count = 0;
  info.image_format = "png";
  SessionWriter writer(options.out_dir, info, rig, options.writer);
  for (const Camera& c : rig.cameras) {
    std::error_code ec;
    fs::create_directories(fs::path(options.out_dir) / "frames" / c.name, ec);
  }
  result.first_frame = info.first_frame;
  result.first_video_frame = first;
  result.cameras.resize(std::size_t(ncam));
  for (int c = 0; c < ncam; ++c) {
    VideoCameraImport& ci = result.cameras[std::size_t(c)];
    const VideoReader& r = *probe[std::size_t(c)];
    ci.camera = r.camera();
    ci.file = r.file();
    ci.codec = r.codec();
    ci.fps = r.fps();
    ci.declared_frames = r.declared();
    ci.offset = offset[std::size_t(c)];
    ci.flash_frame = flash[std::size_t(c)];
  }

  // Clean plate: from the same videos' range, or from separate videos.
  ojson plate_json;
  if (plate_range || !plate_files.empty()) {
    std::vector<std::unique_ptr<VideoReader>> plate_readers;
    if (plate_range) {
      plate_readers = std::move(probe);
      probe = open_all(files);
    } else {
      for (int c = 0; c < ncam; ++c) {
        const Camera& cam = rig.cameras[std::size_t(c)];
        auto r = std::make_unique<VideoReader>(cam.name, plate_files[std::size_t(c)]);
        r->Open();
        if (!r->unreadable().empty()) throw InputError(r->unreadable() + " (its clean-plate video)");
        if (r->width() != cam.width || r->height() != cam.height)
          throw InputError("camera " + cam.name + ": the clean-plate video '" + r->file() + "' is " +
                           SizeText(r->width(), r->height()) + " but the rig's camera is " + SizeText(cam.width, cam.height));
        if (r->declared() > 0 && r->declared() < min_plates)
          throw InputError("camera " + cam.name + ": the clean-plate video '" + r->file() + "' has " +
                           std::to_string(r->declared()) + " frames; the keyer's statistical clean plate needs at least " +
                           std::to_string(min_plates));
        plate_readers.push_back(std::move(r));
      }
    }
    tbb::parallel_for(0, ncam, [&](int c) {
      VideoReader& r = *plate_readers[std::size_t(c)];
      VideoCameraImport& ci = result.cameras[std::size_t(c)];
      // Range plates follow the camera's offset (the same moments for every camera); a plate video is
      // read from its start, as many frames as it has (at most max_plate_frames, spread when the range
      // says how many there are).
      const int begin = plate_range ? plate_first + offset[std::size_t(c)] : 0;
      const int end = plate_range ? plate_end + offset[std::size_t(c)]
                                  : (r.declared() > 0 ? r.declared() : options.max_plate_frames);
      const int n = end - std::max(0, begin);
      const int take = std::min(options.max_plate_frames, std::max(0, n));
      cv::Mat bgr;
      for (int k = 0, want_k = 0; k < take; ++k) {
        const int v = std::max(0, begin) + int((long long)k * n / take);
        const VideoReader::Got got = r.Get(v, &bgr);
        if (got == VideoReader::Got::kEnded) break;
        if (got != VideoReader::Got::kFrame) continue;
        writer.WriteCleanPlate(c, want_k++, bgr);
        ci.plate_frames = want_k;
      }
    });
    for (const VideoCameraImport& ci : result.cameras)
      if (ci.plate_frames < min_plates)
        result.warnings.push_back("camera " + ci.camera + ": only " + std::to_string(ci.plate_frames) +
                                  " clean-plate frames could be read (the keyer wants " + std::to_string(min_plates) +
                                  "); its noise model will be rough");
    plate_json["source"] = plate_range ? "range" : "videos";
    if (plate_range) {
      plate_json["from_s"] = options.plate_from_s;
      plate_json["to_s"] = options.plate_to_s;
      plate_json["video_frames"] = {plate_first, plate_end - 1};
    } else {
      plate_json["videos_dir"] = options.plate_videos_dir;
    }
  } else {
    plate_json["source"] = "none";
    result.warnings.push_back("no clean plate (give --plate-from/--plate-to or --plate-videos): the keyer falls back to "
                              "pure chroma keying");
  }

  // The take, frame by frame, every camera in parallel.
  std::vector<std::map<int, std::string>> missing(static_cast<std::size_t>(ncam));  // frame -> problem
  std::vector<int> last_written(static_cast<std::size_t>(ncam), -1);
  int total_estimate = count;
  if (total_estimate < 0) {
    total_estimate = 1;
    for (int c = 0; c < ncam; ++c)
      total_estimate = std::max(total_estimate, probe[std::size_t(c)]->declared() - offset[std::size_t(c)] - first);
  }
  int last_with_image = -1;  // k of the last session frame any camera has
  for (int k = 0; count < 0 || k < count; ++k) {
    const int frame = info.first_frame + k;
    std::vector<VideoReader::Got> got(static_cast<std::size_t>(ncam));
    tbb::parallel_for(0, ncam, [&](int c) {
      VideoReader& r = *probe[std::size_t(c)];
      const int v = first + k + offset[std::size_t(c)];
      std::string why;
      if (v < 0) {
        got[std::size_t(c)] = VideoReader::Got::kMissing;
        why = "before the start of its video (offset " + std::to_string(offset[std::size_t(c)]) + ")";
      } else {
        cv::Mat bgr;
        got[std::size_t(c)] = r.Get(v, &bgr);
        if (got[std::size_t(c)] == VideoReader::Got::kFrame) {
          if (bgr.cols == rig.cameras[std::size_t(c)].width && bgr.rows == rig.cameras[std::size_t(c)].height) {
            writer.WriteFrame(c, frame, bgr);
            last_written[std::size_t(c)] = frame;
            ++result.cameras[std::size_t(c)].frames_written;
            return;
          }
          got[std::size_t(c)] = VideoReader::Got::kMissing;
          why = "decoded at " + SizeText(bgr.cols, bgr.rows) + ", not the camera's size";
        } else if (got[std::size_t(c)] == VideoReader::Got::kMissing) {
          why = "skipped by the decoder (damaged or undecodable data in '" + r.file() + "')";
        } else if (!r.unreadable().empty()) {
          why = "its video '" + r.file() + "' cannot be opened";
        } else {
          why = "past the end of '" + r.file() + "' (" + std::to_string(r.last_index() + 1) + " frames)";
          if (r.Truncated())
            why = "past the end of '" + r.file() + "', which holds " + std::to_string(r.last_index() + 1) + " of the " +
                  std::to_string(r.declared()) + " frames it declares (a cut or damaged file)";
        }
      }
      missing[std::size_t(c)][frame] = why;
    });
    if (std::any_of(got.begin(), got.end(), [](VideoReader::Got g) { return g == VideoReader::Got::kFrame; }))
      last_with_image = k;
    if (count < 0 && std::all_of(got.begin(), got.end(), [](VideoReader::Got g) { return g == VideoReader::Got::kEnded; }))
      break;
    if (k + 1 > total_estimate) total_estimate = k + 1;
    if (options.progress) options.progress(k + 1, count >= 0 ? count : total_estimate);
  }
  // Without a count the session ends with the last frame any camera has.
  result.frame_count = count >= 0 ? count : last_with_image + 1;
  const int end_frame = info.first_frame + result.frame_count;
  for (auto& m : missing) m.erase(m.lower_bound(end_frame), m.end());

  for (int c = 0; c < ncam; ++c) {
    VideoReader& r = *probe[std::size_t(c)];
    VideoCameraImport& ci = result.cameras[std::size_t(c)];
    // A cut file's last frame may be half decoded (from a partial packet): removed and flagged.
    if (r.Truncated() && last_written[std::size_t(c)] >= 0) {
      const int f = last_written[std::size_t(c)];
      std::error_code ec;
      fs::remove(SessionLayout(options.out_dir).FramePath(ci.camera, f, "png"), ec);
      --ci.frames_written;
      missing[std::size_t(c)][f] = "the last frame before the cut in '" + r.file() + "' (possibly damaged, removed)";
    }
    ci.frames_flagged = int(missing[std::size_t(c)].size());
    if (!r.unreadable().empty())
      ci.problems.push_back(r.unreadable() + "; all " + std::to_string(ci.frames_flagged) + " session frames flagged");
    if (r.Truncated())
      ci.problems.push_back("camera " + ci.camera + ": '" + r.file() + "' ends after " + std::to_string(r.last_index() + 1) +
                            " of the " + std::to_string(r.declared()) + " frames it declares (a cut or damaged file); " +
                            std::to_string(ci.frames_flagged) + " session frames flagged");
    if (r.skipped() > 0)
      ci.problems.push_back("camera " + ci.camera + ": the decoder skipped " + std::to_string(r.skipped()) +
                            " frames of '" + r.file() + "' (damaged data); they are flagged, the frames after keep their place");
    if (r.undecodable() > 0)
      ci.problems.push_back("camera " + ci.camera + ": " + std::to_string(r.undecodable()) + " frames of '" + r.file() +
                            "' could not be converted to 8-bit colour; they are flagged");
    if (ci.problems.empty() && ci.frames_flagged > 0)
      ci.problems.push_back("camera " + ci.camera + ": " + std::to_string(ci.frames_flagged) +
                            " session frames have no image in '" + r.file() + "' (offset " + std::to_string(ci.offset) +
                            ", the video has " + std::to_string(r.last_index() + 1) + " frames)");
    result.frames_written += ci.frames_written;
    result.frames_flagged += ci.frames_flagged;
  }

  ojson video;
  video["source"] = "video files";
  video["sync"] = options.sync == VideoSync::kFlash ? "flash" : "frame_index";
  video["first_video_frame"] = first;
  video["clean_plate"] = plate_json;
  video["frames_missing"] = result.frames_flagged;
  ojson cams = ojson::array();
  ojson miss = ojson::array();
  for (int c = 0; c < ncam; ++c) {
    const VideoCameraImport& ci = result.cameras[std::size_t(c)];
    ojson j;
    j["camera"] = ci.camera;
    j["file"] = fs::absolute(ci.file).lexically_normal().string();
    j["codec"] = ci.codec;
    j["fps"] = ci.fps;
    j["declared_frames"] = ci.declared_frames;
    j["offset"] = ci.offset;
    if (ci.flash_frame >= 0) j["flash_frame"] = ci.flash_frame;
    j["frames_written"] = ci.frames_written;
    j["frames_flagged"] = ci.frames_flagged;
    j["clean_plate_frames"] = ci.plate_frames;
    j["problems"] = ci.problems;
    cams.push_back(j);
    std::vector<MissingRun> runs;
    for (const auto& [f, problem] : missing[std::size_t(c)]) AddMissing(&runs, f, problem);
    for (const MissingRun& m : runs)
      miss.push_back({{"camera", ci.camera}, {"frames", {m.first, m.last}}, {"problem", m.problem}});
  }
  video["cameras"] = cams;
  video["missing"] = miss;
  if (!result.warnings.empty()) video["warnings"] = result.warnings;
  ojson extra;
  extra["video"] = video;
  writer.SetExtraJson(extra.dump());
  writer.SetFrameCount(result.frame_count);
  writer.Finish();
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace hullcap::capture
