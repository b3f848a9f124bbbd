#include "capture/keying/key_session.h"

#include "capture/keying/key_frame.h"
#include "capture/keying/key_preview.h"
#include "common/atomic_file.h"
#include "common/free_space.h"
#include "common/grey_png_encode.h"
#include "common/image_codec.h"
#include "common/image_file.h"
#include "common/input_error.h"
#include "session/session.h"
#include "session/session_layout.h"

#include <nlohmann/json.hpp>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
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

// Masks through the grey encoder (common/grey_png_encode.h): a fifth of OpenCV's time, same pixels.
void WritePng(const std::string& path, const cv::Mat& img, int compression) {
  const std::vector<std::uint8_t> buf = EncodeGreyPng(img, compression);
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

CameraModelBuild BuildCameraModel(const Session& session, int camera, const KeySessionOptions& options,
                                  CleanPlateStats* stats_out) {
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
  // Once per camera: the model's statistics, which the tuning uses too.
  CleanPlateStats stats = ComputeCleanPlateStats(cam.name, cam.width, cam.height, plates);
  if (options.auto_tune && !plates.empty()) {
    std::vector<cv::Mat> frames;
    const int first = options.first_frame >= 0 ? options.first_frame : session.first_frame();
    const int n = options.frame_count >= 0 ? std::min(options.frame_count, session.end_frame() - first)
                                           : session.end_frame() - first;
    for (int f : Spread(first, n, options.tune_frames)) {
      cv::Mat img = session.ReadFrame(camera, f);
      if (!img.empty()) frames.push_back(std::move(img));
    }
    out.tuning = AutoTune(cam.name, cam.width, cam.height, plates, frames, settings, options.tune, &stats);
    settings = out.tuning.options;
    out.tuned = true;
  } else {
    out.tuning.options = settings;
  }
  stats.warnings.insert(stats.warnings.begin(), plate_warnings.begin(), plate_warnings.end());
  out.model = KeyerModel::Build(cam.name, cam.width, cam.height, stats, settings,
                                HardShadowRegion(cam, session.rig().capture_volume, settings.shadow.floor_reach));
  if (stats_out) *stats_out = std::move(stats);
  return out;
}

std::vector<int> KeySessionPlan::Frames() const {
  std::vector<int> frames;
  for (int f = first_frame; f < first_frame + frame_count; ++f) frames.push_back(f);
  return frames;
}

bool KeySessionPlan::IsPreviewFrame(int frame) const {
  return std::binary_search(preview_frames.begin(), preview_frames.end(), frame);
}

KeySessionPlan PlanKeySession(const Session& session, const KeySessionOptions& options,
                              const CameraModelProvider& build_models, bool prepare_outputs) {
  const std::string err = options.Check();
  if (!err.empty()) throw InputError(err);
  const Rig& rig = session.rig();
  KeySessionPlan plan;
  plan.options = options;
  if (options.cameras.empty()) {
    for (int c = 0; c < rig.CameraCount(); ++c) plan.cameras.push_back(c);
  } else {
    for (const std::string& name : options.cameras) {
      const int c = rig.FindCamera(name);
      if (c < 0) throw InputError("the session's rig has no camera '" + name + "'");
      plan.cameras.push_back(c);
    }
  }
  const int first = options.first_frame >= 0 ? options.first_frame : session.first_frame();
  if (first < session.first_frame() || first > session.end_frame())
    throw InputError("first frame " + std::to_string(first) + " is outside the session's frames " +
                     std::to_string(session.first_frame()) + ".." + std::to_string(session.end_frame() - 1));
  const int count = options.frame_count >= 0 ? std::min(options.frame_count, session.end_frame() - first)
                                             : session.end_frame() - first;
  plan.first_frame = first;
  plan.frame_count = count;
  const SessionLayout layout(session.dir());
  const fs::path out_dir = layout.SilhouettesDir();
  const fs::path truth_dir = layout.TruthSilhouettesDir();
  plan.out_dir = out_dir.string();
  plan.truth_dir = truth_dir.string();
  if (options.write_masks && prepare_outputs) {
    double pixels = 0;
    for (int c : plan.cameras) pixels += double(rig.cameras[c].width) * rig.cameras[c].height;
    RequireFreeSpace(session.dir(), std::uintmax_t(pixels * count * kMinPngMaskBytesPerPixel),
                     "the silhouettes of " + std::to_string(count) + " frames");
  }
  std::error_code ec;
  for (int c : plan.cameras) {
    if (!prepare_outputs) break;
    fs::create_directories(out_dir / rig.cameras[c].name, ec);
    if (ec) throw InputError("cannot create " + (out_dir / rig.cameras[c].name).string() + ": " + ec.message());
  }
  // Models, one per camera (reading the clean plates dominates; cameras in parallel). Each model is a
  // function of its camera's files alone, whatever the number of threads.
  if (build_models) {
    plan.builds = build_models(plan.cameras);
    if (plan.builds.size() != plan.cameras.size())
      throw InputError("keyer models: " + std::to_string(plan.builds.size()) + " built for " +
                       std::to_string(plan.cameras.size()) + " cameras");
  } else {
    plan.builds.resize(plan.cameras.size());
    tbb::parallel_for(std::size_t(0), plan.cameras.size(),
                      [&](std::size_t i) { plan.builds[i] = BuildCameraModel(session, plan.cameras[i], options); });
  }
  for (const CameraModelBuild& b : plan.builds) {
    for (const std::string& w : b.model.warnings()) plan.warnings.push_back(w);
    if (prepare_outputs && (options.preview_count > 0 || options.preview_every > 0))
      fs::create_directories(layout.PreviewDir(b.model.camera()), ec);
  }
  std::set<int> previews;
  if (options.preview_every > 0) {
    for (int f = first; f < first + count; f += options.preview_every) previews.insert(f);
  } else {
    for (int f : Spread(first, count, options.preview_count)) previews.insert(f);
  }
  plan.preview_frames.assign(previews.begin(), previews.end());
  plan.evaluate = options.evaluate && fs::is_directory(truth_dir);
  if (options.evaluate && !plan.evaluate)
    plan.warnings.push_back("no true silhouettes at " + truth_dir.string() + "; nothing to evaluate against");
  return plan;
}

FrameImage ReadCameraImage(const Session& session, int camera, int frame) {
  FrameImage in;
  const std::string& name = session.rig().cameras.at(std::size_t(camera)).name;
  const std::string path = session.FramePath(camera, frame);
  if (!fs::exists(path)) {
    in.problem = "camera " + name + ", frame " + std::to_string(frame) + ": missing file " + path;
    return in;
  }
  // The header's size is checked against the rig before decoding (a damaged header cannot claim
  // gigabytes); a decoded image of the wrong size is left to KeyFrame, which flags it.
  const Camera& cam = session.rig().cameras[std::size_t(camera)];
  int w = 0, h = 0;
  if (ImageHeaderSize(path, &w, &h) && (w != cam.width || h != cam.height)) {
    in.wrong_size = true;
    in.problem = "camera " + name + ", frame " + std::to_string(frame) + ": wrong size " + std::to_string(w) + "x" +
                 std::to_string(h) + " in the header of " + path + ", the rig says " + std::to_string(cam.width) + "x" +
                 std::to_string(cam.height);
    return in;
  }
  const ImageRead ir = ReadImageFile(path, kDecodeColour, 0, 0);
  in.image = ir.image;
  if (!ir.ok()) in.problem = "camera " + name + ", frame " + std::to_string(frame) + ": " + ir.why + " " + path;
  return in;
}

KeyedCameraFrame KeyCameraImage(const KeySessionPlan& plan, std::size_t ci, int frame, const FrameImage& in,
                                KeyScratch* scratch, const std::function<void(const std::string&)>& warn, cv::Mat* mask,
                                double* keying_seconds) {
  const KeyerModel& model = plan.builds[ci].model;
  KeyedCameraFrame out;
  KeyedFrameRecord& rec = out.record;
  rec.frame = frame;
  KeyFrameOptions ko;
  ko.frame = frame;
  ko.parallel_rows = false;
  const double k0 = Now();
  KeyResult r = KeyFrame(model, in.image, ko, scratch);
  *keying_seconds = Now() - k0;
  if (in.wrong_size) r.flags = (r.flags & ~std::uint32_t(kFlagMissing)) | kFlagWrongSize;
  if (!in.problem.empty()) r.warnings.assign(1, in.problem + "; silhouette flagged");
  rec.flags = r.flags;
  rec.foreground_fraction = r.foreground_fraction;
  for (const std::string& w : r.warnings) {
    rec.warning += (rec.warning.empty() ? "" : "; ") + w;
    if (warn) warn(w);
  }
  *mask = std::move(r.mask);
  return out;
}

void WriteCameraOutputs(const SessionLayout& layout, const KeySessionPlan& plan, std::size_t ci, int frame,
                        const cv::Mat& image, const cv::Mat& mask, KeyedCameraFrame* out, std::vector<std::string>* files) {
  const KeySessionOptions& options = plan.options;
  const KeyerModel& model = plan.builds[ci].model;
  const std::uint32_t flags = out->record.flags;
  if (options.write_masks && !mask.empty()) {
    const std::string mask_path = layout.SilhouettePath(model.camera(), frame);
    WritePng(mask_path, mask, options.png_compression);
    files->push_back(mask_path);
    out->mask_written = true;
  }
  if (plan.IsPreviewFrame(frame)) {
    const cv::Mat p = MakeKeyPreview(image, mask, flags, model.camera() + " frame " + std::to_string(frame));
    const std::vector<std::uint8_t> buf = EncodeJpeg(p, 85);
    const std::string preview_path = layout.PreviewPath(model.camera(), frame);
    WriteFileAtomically(preview_path, buf.data(), buf.size());
    files->push_back(preview_path);
    out->preview_written = true;
  }
  if (plan.evaluate && (flags & kUnusableFlags) == 0) {  // flagged frames are bad input, not keying accuracy
    const cv::Mat truth = ReadImageFile(layout.TruthSilhouettePath(model.camera(), frame), kDecodeGrey, 0, 0).image;
    if (!truth.empty() && truth.size() == mask.size()) {
      out->comparison = CompareMasks(mask, truth);
      out->evaluated = true;
    }
  }
}

namespace {
// One camera of one frame: read, key, write the mask and the preview, compare with the truth.
KeyedCameraFrame KeyCameraFrame(const Session& session, const KeySessionPlan& plan, std::size_t ci, int frame,
                                KeyScratch* scratch, const std::function<void(const std::string&)>& warn,
                                std::vector<std::string>* files, double* keying_seconds, cv::Mat* kept = nullptr) {
  const FrameImage in = ReadCameraImage(session, plan.cameras[ci], frame);
  cv::Mat mask;
  KeyedCameraFrame out = KeyCameraImage(plan, ci, frame, in, scratch, warn, &mask, keying_seconds);
  WriteCameraOutputs(SessionLayout(session.dir()), plan, ci, frame, in.image, mask, &out, files);
  if (kept) *kept = std::move(mask);
  return out;
}

ojson ComparisonJson(const MaskComparison& m) { return {{"tp", m.tp}, {"fp", m.fp}, {"fn", m.fn}, {"tn", m.tn}}; }
}  // namespace

KeySessionFrameResult KeySessionFrame(const Session& session, const KeySessionPlan& plan, int frame,
                                      const std::function<void(const std::string&)>& warning,
                                      const std::function<void()>& camera_done, std::vector<cv::Mat>* masks) {
  if (frame < plan.first_frame || frame >= plan.first_frame + plan.frame_count)
    throw InputError("frame " + std::to_string(frame) + " is outside the keyed frames " +
                     std::to_string(plan.first_frame) + ".." + std::to_string(plan.first_frame + plan.frame_count - 1));
  KeySessionFrameResult res;
  res.frame = frame;
  res.cameras.resize(plan.cameras.size());
  std::vector<std::vector<std::string>> files(plan.cameras.size());
  std::vector<double> seconds(plan.cameras.size(), 0.0);
  std::mutex mu;
  const auto warn = [&](const std::string& s) {
    if (!warning) return;
    std::lock_guard<std::mutex> lock(mu);
    warning(s);
  };
  if (masks) masks->assign(plan.cameras.size(), cv::Mat());
  tbb::enumerable_thread_specific<KeyScratch> scratch;
  tbb::parallel_for(std::size_t(0), plan.cameras.size(), [&](std::size_t ci) {
    res.cameras[ci] = KeyCameraFrame(session, plan, ci, frame, &scratch.local(), warn, &files[ci], &seconds[ci],
                                     masks ? &(*masks)[ci] : nullptr);
    if (camera_done) {
      std::lock_guard<std::mutex> lock(mu);
      camera_done();
    }
  });
  for (std::size_t ci = 0; ci < plan.cameras.size(); ++ci) {
    res.files.insert(res.files.end(), files[ci].begin(), files[ci].end());
    res.keying_seconds += seconds[ci];
  }
  return res;
}

std::string KeySessionFrameResult::ToJson() const {
  ojson j;
  j["frame"] = frame;
  ojson cams = ojson::array();
  for (const KeyedCameraFrame& c : cameras) {
    ojson cj;
    cj["flags"] = c.record.flags;
    cj["foreground_fraction"] = c.record.foreground_fraction;  // shortest text that reads back exactly
    cj["warning"] = c.record.warning;
    cj["mask"] = c.mask_written;
    cj["preview"] = c.preview_written;
    if (c.evaluated) cj["comparison"] = ComparisonJson(c.comparison);
    cams.push_back(cj);
  }
  j["cameras"] = cams;
  return j.dump();
}

KeySessionFrameResult KeySessionFrameResult::FromJson(const std::string& json_text, const std::string& source) {
  KeySessionFrameResult res;
  try {
    const ojson j = ojson::parse(json_text);
    res.frame = j.at("frame").get<int>();
    for (const ojson& cj : j.at("cameras")) {
      KeyedCameraFrame c;
      c.record.frame = res.frame;
      c.record.flags = cj.at("flags").get<std::uint32_t>();
      c.record.foreground_fraction = cj.at("foreground_fraction").get<double>();
      c.record.warning = cj.at("warning").get<std::string>();
      c.mask_written = cj.at("mask").get<bool>();
      c.preview_written = cj.at("preview").get<bool>();
      if (cj.contains("comparison")) {
        const ojson& m = cj.at("comparison");
        c.evaluated = true;
        c.comparison.tp = m.at("tp").get<long long>();
        c.comparison.fp = m.at("fp").get<long long>();
        c.comparison.fn = m.at("fn").get<long long>();
        c.comparison.tn = m.at("tn").get<long long>();
      }
      res.cameras.push_back(c);
    }
  } catch (const nlohmann::json::exception& e) {
    throw InputError(source + ": not a keyed frame record (" + e.what() + ")");
  }
  return res;
}

KeySessionResult FinishKeySession(const Session& session, const KeySessionPlan& plan,
                                  const std::vector<KeySessionFrameResult>& frames) {
  const std::size_t ncams = plan.cameras.size();
  const int count = plan.frame_count;
  if (int(frames.size()) != count)
    throw InputError("keying " + session.dir() + ": " + std::to_string(frames.size()) + " frame results for " +
                     std::to_string(count) + " frames");
  for (int fi = 0; fi < count; ++fi)
    if (frames[fi].frame != plan.first_frame + fi || frames[fi].cameras.size() != ncams)
      throw InputError("keying " + session.dir() + ": the result of frame " + std::to_string(plan.first_frame + fi) +
                       " is missing or does not match the session's cameras");
  KeySessionResult res;
  res.cameras = int(ncams);
  res.report.session = session.dir();
  res.report.first_frame = plan.first_frame;
  res.report.frame_count = count;
  res.report.cameras.resize(ncams);
  for (std::size_t i = 0; i < ncams; ++i) {
    CameraKeyingRecord& rec = res.report.cameras[i];
    const KeyerModel& m = plan.builds[i].model;
    rec.camera = m.camera();
    rec.mode = ToString(m.mode());
    rec.clean_plate_frames = m.clean_plate_frames();
    rec.settings = m.options();
    rec.auto_tuned = plan.builds[i].tuned;
    rec.tuning = plan.builds[i].tuned ? plan.builds[i].tuning.Summary() : "";
    rec.warnings = m.warnings();
    rec.frames.resize(count);
    res.chroma_only_cameras += m.mode() == KeyerMode::kChromaOnly;
  }
  for (int fi = 0; fi < count; ++fi) {
    for (std::size_t ci = 0; ci < ncams; ++ci) {
      const KeyedCameraFrame& c = frames[fi].cameras[ci];
      res.report.cameras[ci].frames[fi] = c.record;
      res.masks_written += c.mask_written;
      res.previews_written += c.preview_written;
    }
    res.keying_seconds += frames[fi].keying_seconds;
  }
  res.frames_keyed = int(ncams) * count;
  for (std::size_t ci = 0; ci < ncams; ++ci) {
    CameraKeyingRecord& rec = res.report.cameras[ci];
    res.flagged += rec.FlaggedFrames();
    if (!plan.evaluate) continue;
    CameraEvaluation e;
    for (int fi = 0; fi < count; ++fi) {
      const KeyedCameraFrame& c = frames[fi].cameras[ci];
      if (!c.evaluated) continue;
      e.total += c.comparison;
      ++e.frames;
      const double iou = c.comparison.iou();
      if (iou < e.min_frame_iou) e.min_frame_iou = iou, e.min_frame = plan.first_frame + fi;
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
  const SessionLayout layout(session.dir());
  SaveKeyingReport(res.report, layout.KeyingReport());
  WriteFileAtomically(layout.KeyOptions(), plan.options.ToJson());
  return res;
}

KeySessionResult KeySession(const Session& session, const KeySessionOptions& options,
                            const KeySessionCallbacks& callbacks) {
  const double t0 = Now();
  std::mutex mu;
  const auto warn = [&](const std::string& s) {
    if (!callbacks.warning) return;
    std::lock_guard<std::mutex> lock(mu);
    callbacks.warning(s);
  };
  const KeySessionPlan plan = PlanKeySession(session, options);
  for (const std::string& w : plan.warnings) warn(w);

  // Every camera-frame in parallel (a frame's cameras alone would leave cores idle on small rigs).
  const std::size_t ncams = plan.cameras.size();
  const int count = plan.frame_count;
  std::vector<KeySessionFrameResult> frames(count);
  std::vector<std::vector<std::vector<std::string>>> files(count, std::vector<std::vector<std::string>>(ncams));
  std::vector<std::vector<double>> seconds(count, std::vector<double>(ncams, 0.0));
  for (int fi = 0; fi < count; ++fi) {
    frames[fi].frame = plan.first_frame + fi;
    frames[fi].cameras.resize(ncams);
  }
  std::atomic<int> done{0};
  const int total = int(ncams) * count;
  tbb::enumerable_thread_specific<KeyScratch> scratch;
  tbb::parallel_for(0, total, [&](int task) {
    const std::size_t ci = std::size_t(task / std::max(1, count));
    const int fi = task % std::max(1, count);
    frames[fi].cameras[ci] = KeyCameraFrame(session, plan, ci, plan.first_frame + fi, &scratch.local(), warn,
                                            &files[fi][ci], &seconds[fi][ci]);
    const int d = ++done;
    if (callbacks.progress) {
      std::lock_guard<std::mutex> lock(mu);
      callbacks.progress(d, total);
    }
  });
  for (int fi = 0; fi < count; ++fi)
    for (std::size_t ci = 0; ci < ncams; ++ci) {
      frames[fi].files.insert(frames[fi].files.end(), files[fi][ci].begin(), files[fi][ci].end());
      frames[fi].keying_seconds += seconds[fi][ci];
    }
  KeySessionResult res = FinishKeySession(session, plan, frames);
  res.seconds = Now() - t0;
  return res;
}

}  // namespace hullcap::keying
