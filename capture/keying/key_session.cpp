#include "capture/keying/key_session.h"

#include "capture/keying/key_frame.h"
#include "capture/keying/key_preview.h"
#include "rigs/atomic_file.h"
#include "rigs/input_error.h"
#include "rigs/session.h"

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <set>

namespace hullcap::keying {
namespace fs = std::filesystem;
using ojson = nlohmann::ordered_json;

namespace {
std::string Index6(int i) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%06d", i);
  return buf;
}

double Now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Frames spread evenly over [first, first + count).
std::vector<int> Spread(int first, int count, int n) {
  std::vector<int> out;
  if (count <= 0 || n <= 0) return out;
  n = std::min(n, count);
  for (int i = 0; i < n; ++i) out.push_back(first + int((double(i) + 0.5) * count / n));
  return out;
}

void WritePng(const std::string& path, const cv::Mat& img, int compression) {
  std::vector<std::uint8_t> buf;
  if (!cv::imencode(".png", img, buf, {cv::IMWRITE_PNG_COMPRESSION, compression}))
    throw InputError("could not encode " + path);
  WriteFileAtomically(path, buf.data(), buf.size());
}
}  // namespace

std::string KeySessionOptions::Check() const {
  const std::string k = keyer.Check();
  if (!k.empty()) return k;
  const std::string t = tune.Check();
  if (!t.empty()) return t;
  if (tune_frames < 0 || tune_frames > 50) return "key option tune_frames must be in [0, 50]";
  if (first_frame < -1) return "key option first_frame must be -1 (session start) or a frame index";
  if (frame_count < -1) return "key option frame_count must be -1 (to the end) or >= 0";
  if (preview_every < 0) return "key option preview_every must be >= 0";
  if (preview_count < 0 || preview_count > 1000) return "key option preview_count must be in [0, 1000]";
  if (png_compression < 0 || png_compression > 9) return "key option png_compression must be in [0, 9]";
  return "";
}

std::string KeySessionOptions::ToJson() const {
  ojson j;
  j["keyer"] = ojson::parse(keyer.ToJson());
  j["auto_tune"] = auto_tune;
  j["tune"] = {{"target_false_positive_rate", tune.target_false_positive_rate},
               {"threshold_margin", tune.threshold_margin},
               {"min_threshold", tune.min_threshold},
               {"max_threshold", tune.max_threshold},
               {"tune_chroma", tune.tune_chroma},
               {"hue_margin_deg", tune.hue_margin_deg},
               {"max_speckle_fraction", tune.max_speckle_fraction}};
  j["tune_frames"] = tune_frames;
  j["cameras"] = cameras;
  j["first_frame"] = first_frame;
  j["frame_count"] = frame_count;
  j["write_masks"] = write_masks;
  j["preview_every"] = preview_every;
  j["preview_count"] = preview_count;
  j["evaluate"] = evaluate;
  j["png_compression"] = png_compression;
  return j.dump(2) + "\n";
}

std::string KeySessionResult::Summary() const {
  char buf[512];
  std::snprintf(buf, sizeof buf, "keyed %d camera-frames of %d cameras in %.1f s: %d masks, %d flagged, %d previews",
                frames_keyed, cameras, seconds, masks_written, flagged, previews_written);
  std::string s = buf;
  if (chroma_only_cameras) s += ", " + std::to_string(chroma_only_cameras) + " camera(s) without clean plate";
  if (evaluated) {
    std::snprintf(buf, sizeof buf, "; against the true silhouettes IoU %.4f, precision %.4f, recall %.4f",
                  evaluation_total.total.iou(), evaluation_total.total.precision(), evaluation_total.total.recall());
    s += buf;
  }
  return s;
}

CameraModelBuild BuildCameraModel(const Session& session, int camera, const KeySessionOptions& options) {
  const Camera& cam = session.rig().cameras.at(camera);
  CameraModelBuild out;
  std::vector<cv::Mat> plates;
  std::vector<std::string> plate_warnings;
  const int count = session.CleanPlateCount(camera);
  for (int k = 0; k < count; ++k) {
    std::string error;
    cv::Mat p = session.ReadCleanPlate(camera, k, &error);
    if (p.empty()) {
      plate_warnings.push_back(error + "; skipped");
      continue;
    }
    plates.push_back(std::move(p));
  }
  KeyerOptions settings = options.keyer;
  if (options.auto_tune && !plates.empty()) {
    std::vector<cv::Mat> frames;
    const int first = options.first_frame >= 0 ? options.first_frame : session.first_frame();
    const int n = options.frame_count >= 0 ? std::min(options.frame_count, session.end_frame() - first)
                                           : session.end_frame() - first;
    for (int f : Spread(first, n, options.tune_frames)) {
      cv::Mat img = session.ReadFrame(camera, f);
      if (!img.empty()) frames.push_back(std::move(img));
    }
    out.tuning = AutoTune(cam.name, cam.width, cam.height, plates, frames, settings, options.tune);
    settings = out.tuning.options;
    out.tuned = true;
  } else {
    out.tuning.options = settings;
  }
  CleanPlateStats stats = ComputeCleanPlateStats(cam.name, cam.width, cam.height, plates);
  stats.warnings.insert(stats.warnings.begin(), plate_warnings.begin(), plate_warnings.end());
  out.model = KeyerModel::Build(cam.name, cam.width, cam.height, stats, settings);
  return out;
}

KeySessionResult KeySession(const Session& session, const KeySessionOptions& options,
                            const KeySessionCallbacks& callbacks) {
  const std::string err = options.Check();
  if (!err.empty()) throw InputError(err);
  const double t0 = Now();
  const Rig& rig = session.rig();
  std::vector<int> cams;
  if (options.cameras.empty()) {
    for (int c = 0; c < rig.CameraCount(); ++c) cams.push_back(c);
  } else {
    for (const std::string& name : options.cameras) {
      const int c = rig.FindCamera(name);
      if (c < 0) throw InputError("the session's rig has no camera '" + name + "'");
      cams.push_back(c);
    }
  }
  const int first = options.first_frame >= 0 ? options.first_frame : session.first_frame();
  if (first < session.first_frame() || first > session.end_frame())
    throw InputError("first frame " + std::to_string(first) + " is outside the session's frames " +
                     std::to_string(session.first_frame()) + ".." + std::to_string(session.end_frame() - 1));
  const int count = options.frame_count >= 0 ? std::min(options.frame_count, session.end_frame() - first)
                                             : session.end_frame() - first;
  const fs::path out_dir = fs::path(session.dir()) / "silhouettes";
  const fs::path truth_dir = fs::path(session.dir()) / "ground_truth" / "silhouettes";
  std::error_code ec;
  for (int c : cams) {
    fs::create_directories(out_dir / rig.cameras[c].name, ec);
    if (ec) throw InputError("cannot create " + (out_dir / rig.cameras[c].name).string() + ": " + ec.message());
  }

  std::mutex mu;
  const auto warn = [&](const std::string& s) {
    if (!callbacks.warning) return;
    std::lock_guard<std::mutex> lock(mu);
    callbacks.warning(s);
  };

  // Models, one per camera (reading the clean plates dominates; cameras in parallel).
  std::vector<CameraModelBuild> builds(cams.size());
  tbb::parallel_for(std::size_t(0), cams.size(), [&](std::size_t i) { builds[i] = BuildCameraModel(session, cams[i], options); });

  KeySessionResult res;
  res.cameras = int(cams.size());
  res.report.session = session.dir();
  res.report.first_frame = first;
  res.report.frame_count = count;
  res.report.cameras.resize(cams.size());
  for (std::size_t i = 0; i < cams.size(); ++i) {
    CameraKeyingRecord& rec = res.report.cameras[i];
    const KeyerModel& m = builds[i].model;
    rec.camera = m.camera();
    rec.mode = ToString(m.mode());
    rec.clean_plate_frames = m.clean_plate_frames();
    rec.settings = m.options();
    rec.auto_tuned = builds[i].tuned;
    rec.tuning = builds[i].tuned ? builds[i].tuning.Summary() : "";
    rec.warnings = m.warnings();
    rec.frames.resize(count);
    res.chroma_only_cameras += m.mode() == KeyerMode::kChromaOnly;
    for (const std::string& w : m.warnings()) warn(w);
    if (options.preview_count > 0 || options.preview_every > 0) fs::create_directories(out_dir / "preview" / rec.camera, ec);
  }
  std::set<int> preview_frames;
  if (options.preview_every > 0) {
    for (int f = first; f < first + count; f += options.preview_every) preview_frames.insert(f);
  } else {
    for (int f : Spread(first, count, options.preview_count)) preview_frames.insert(f);
  }
  const bool evaluate = options.evaluate && fs::is_directory(truth_dir);
  if (options.evaluate && !evaluate)
    warn("no true silhouettes at " + truth_dir.string() + "; nothing to evaluate against");
  std::vector<CameraEvaluation> eval(cams.size());
  std::vector<std::vector<MaskComparison>> per_frame(cams.size(), std::vector<MaskComparison>(count));
  std::vector<std::vector<char>> evaluated(cams.size(), std::vector<char>(count, 0));

  std::atomic<int> done{0}, masks{0}, previews{0};
  std::atomic<long long> keying_ns{0};
  const int total = int(cams.size()) * count;
  tbb::enumerable_thread_specific<KeyScratch> scratch;
  tbb::parallel_for(0, total, [&](int task) {
    const std::size_t ci = std::size_t(task / std::max(1, count));
    const int fi = task % std::max(1, count);
    const int frame = first + fi;
    const int camera = cams[ci];
    const KeyerModel& model = builds[ci].model;
    KeyedFrameRecord& rec = res.report.cameras[ci].frames[fi];
    rec.frame = frame;

    const std::string path = session.FramePath(camera, frame);
    cv::Mat image;
    std::string read_problem;
    if (!fs::exists(path)) {
      read_problem = "camera " + model.camera() + ", frame " + std::to_string(frame) + ": missing file " + path;
    } else {
      image = cv::imread(path, cv::IMREAD_COLOR);
      if (image.empty())
        read_problem = "camera " + model.camera() + ", frame " + std::to_string(frame) +
                       ": unreadable or truncated image " + path;
    }
    KeyFrameOptions ko;
    ko.frame = frame;
    ko.parallel_rows = false;
    const double k0 = Now();
    KeyResult r = KeyFrame(model, image, ko, &scratch.local());
    keying_ns += (long long)((Now() - k0) * 1e9);
    if (!read_problem.empty()) r.warnings.assign(1, read_problem + "; silhouette flagged");
    rec.flags = r.flags;
    rec.foreground_fraction = r.foreground_fraction;
    for (const std::string& w : r.warnings) {
      rec.warning += (rec.warning.empty() ? "" : "; ") + w;
      warn(w);
    }
    if (options.write_masks && !r.mask.empty()) {
      WritePng((out_dir / model.camera() / (Index6(frame) + ".png")).string(), r.mask, options.png_compression);
      ++masks;
    }
    if (preview_frames.count(frame)) {
      const cv::Mat p = MakeKeyPreview(image, r.mask, r.flags, model.camera() + " frame " + std::to_string(frame));
      std::vector<std::uint8_t> buf;
      cv::imencode(".jpg", p, buf, {cv::IMWRITE_JPEG_QUALITY, 85});
      WriteFileAtomically((out_dir / "preview" / model.camera() / (Index6(frame) + ".jpg")).string(), buf.data(),
                          buf.size());
      ++previews;
    }
    if (evaluate && r.usable()) {  // flagged frames are bad input, not keying accuracy
      const cv::Mat truth = cv::imread((truth_dir / model.camera() / (Index6(frame) + ".png")).string(), cv::IMREAD_GRAYSCALE);
      if (!truth.empty() && truth.size() == r.mask.size()) {
        per_frame[ci][fi] = CompareMasks(r.mask, truth);
        evaluated[ci][fi] = 1;
      }
    }
    const int d = ++done;
    if (callbacks.progress) {
      std::lock_guard<std::mutex> lock(mu);
      callbacks.progress(d, total);
    }
  });

  for (std::size_t ci = 0; ci < cams.size(); ++ci) {
    CameraKeyingRecord& rec = res.report.cameras[ci];
    res.flagged += rec.FlaggedFrames();
    if (!evaluate) continue;
    CameraEvaluation& e = eval[ci];
    for (int fi = 0; fi < count; ++fi) {
      if (!evaluated[ci][fi]) continue;
      e.total += per_frame[ci][fi];
      ++e.frames;
      const double iou = per_frame[ci][fi].iou();
      if (iou < e.min_frame_iou) e.min_frame_iou = iou, e.min_frame = first + fi;
    }
    rec.has_evaluation = e.frames > 0;
    rec.evaluation = e;
    if (e.frames > 0) {
      res.evaluated = true;
      res.evaluation_total.total += e.total;
      res.evaluation_total.frames += e.frames;
      if (e.min_frame_iou < res.evaluation_total.min_frame_iou)
        res.evaluation_total.min_frame_iou = e.min_frame_iou, res.evaluation_total.min_frame = e.min_frame;
    }
  }
  res.frames_keyed = done;
  res.masks_written = masks;
  res.previews_written = previews;
  res.keying_seconds = double(keying_ns.load()) * 1e-9;
  SaveKeyingReport(res.report, (out_dir / "keying.json").string());
  WriteFileAtomically((out_dir / "key_options.json").string(), options.ToJson());
  res.seconds = Now() - t0;
  return res;
}

}  // namespace hullcap::keying
