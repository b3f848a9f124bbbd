// Keys a whole session (docs/keying.md): per camera a KeyerModel from the clean plate (auto-tuned
// unless turned off), then every frame of every camera in parallel. Writes
//   <session>/silhouettes/<camera>/<frame, 6 digits>.png  (255 = foreground; none for missing frames)
//   <session>/silhouettes/preview/<camera>/<frame>.jpg    (overlays, a few frames per camera)
//   <session>/silhouettes/keying.json                     (settings and per-frame flags)
//   <session>/silhouettes/key_options.json                (the options of the run)
// A bad frame or camera is flagged and reported; the session continues.
#pragma once

#include "capture/keying/auto_tune.h"
#include "capture/keying/keyer_model.h"
#include "capture/keying/key_frame.h"
#include "capture/keying/keying_report.h"
#include "session/frameset.h"
#include "session/session_layout.h"

#include <functional>
#include <string>
#include <vector>

namespace hullcap {
class Session;
}

namespace hullcap::keying {

struct KeySessionOptions {
  KeyerOptions keyer;              // base settings (auto-tuning refines them per camera)
  bool auto_tune = true;
  AutoTuneOptions tune;
  int tune_frames = 3;             // frames per camera the tuning checks, spread over the session
  std::vector<std::string> cameras;  // empty = all cameras of the rig
  int first_frame = -1;            // -1 = the session's first
  int frame_count = -1;            // -1 = to the session's end
  bool write_masks = true;
  int preview_every = 0;           // > 0: a preview every N frames; 0: preview_count per camera
  int preview_count = 3;           // spread over the frames (0 = no previews)
  bool evaluate = false;           // compare with <session>/ground_truth/silhouettes when present
  int png_compression = 1;         // 0..9; masks are lossless either way
  std::string Check() const;       // empty or a sentence naming the field
  std::string ToJson() const;      // the options as run (key_options.json)
};

struct KeySessionResult {
  KeyingReport report;
  int cameras = 0;
  int frames_keyed = 0;            // camera-frames keyed
  int masks_written = 0;
  int flagged = 0;                 // camera-frames flagged unusable
  int previews_written = 0;
  int chroma_only_cameras = 0;
  bool evaluated = false;
  CameraEvaluation evaluation_total;  // over all cameras, when evaluated
  double seconds = 0;
  double keying_seconds = 0;       // of which the keying itself (summed over threads)
  std::string Summary() const;
};

struct KeySessionCallbacks {
  std::function<void(int done, int total)> progress;    // serialised; after each camera-frame
  std::function<void(const std::string&)> warning;      // serialised; one sentence each
};

// Throws InputError for bad options, an unknown camera name, or an unwritable output folder.
// PlanKeySession, then every frame (camera-frames in parallel), then FinishKeySession.
KeySessionResult KeySession(const Session& session, const KeySessionOptions& options,
                            const KeySessionCallbacks& callbacks = {});

// The same work in three parts, for a runner that spreads the frames over processes
// (docs/distributed.md): a plan built identically in every process, one call per frame, and the
// session's files from the frames' results in frame order.

// Builds the per-camera model from a session's clean plate (chroma-only with a warning when it
// has none), auto-tuned with `tune_frames` frames when `auto_tune`. For live or distributed use.
struct CameraModelBuild {
  KeyerModel model;
  AutoTuneResult tuning;  // tuning.options == model.options(); notes empty when not tuned
  bool tuned = false;
};

// Everything per session: cameras, frames, the per-camera models (auto-tuned from the clean plates and
// a few spread frames; the result does not depend on the number of threads), the preview frames.
struct KeySessionPlan {
  KeySessionOptions options;
  std::vector<int> cameras;              // rig indices, in the order keyed
  std::vector<CameraModelBuild> builds;  // one per entry of `cameras`
  int first_frame = 0;
  int frame_count = 0;
  std::vector<int> preview_frames;       // ascending
  bool evaluate = false;                 // options.evaluate and the true silhouettes exist
  std::string out_dir;                   // <session>/silhouettes
  std::string truth_dir;                 // <session>/ground_truth/silhouettes
  std::vector<std::string> warnings;     // the models' warnings, a missing truth folder
  std::vector<int> Frames() const;       // first_frame .. first_frame + frame_count - 1
  bool IsPreviewFrame(int frame) const;
};
// Throws InputError for bad options, an unknown camera, a first frame outside the session, or an
// output folder that cannot be created (it creates the camera and preview folders).
// build_models, when given, provides the models of the plan's cameras (rig indices, in order; one
// build each) instead of BuildCameraModel in parallel: a distributed run builds each camera's model in
// one rank and shares it (camera_model_wire.h). It must return what BuildCameraModel would.
using CameraModelProvider = std::function<std::vector<CameraModelBuild>(const std::vector<int>& cameras)>;
// prepare_outputs = false (frames keyed in memory): no free-space check, no folder created.
KeySessionPlan PlanKeySession(const Session& session, const KeySessionOptions& options,
                              const CameraModelProvider& build_models = nullptr, bool prepare_outputs = true);

// One camera of one keyed frame.
struct KeyedCameraFrame {
  KeyedFrameRecord record;     // flags, foreground fraction, warnings (one sentence each, "; ")
  bool mask_written = false;
  bool preview_written = false;
  bool evaluated = false;      // compared with the true silhouette (usable frames only)
  MaskComparison comparison;   // when evaluated
};

struct KeySessionFrameResult {
  int frame = 0;
  std::vector<KeyedCameraFrame> cameras;  // in the plan's camera order
  std::vector<std::string> files;         // every file written (masks, previews), absolute
  double keying_seconds = 0;              // not part of the JSON form
  // Deterministic JSON (no timings): the frame's record; FromJson throws InputError naming `source`.
  std::string ToJson() const;
  static KeySessionFrameResult FromJson(const std::string& json_text, const std::string& source);
};
// Keys every camera of one frame (cameras in parallel) and writes its masks and previews atomically.
// A missing or bad image is a flagged camera, not an exception. warning: one call per sentence
// (serialised); camera_done after each camera (serialised). masks, when given, receives per plan
// camera the silhouette written (empty for a missing image), for a stage that carves it next.
KeySessionFrameResult KeySessionFrame(const Session& session, const KeySessionPlan& plan, int frame,
                                      const std::function<void(const std::string&)>& warning = nullptr,
                                      const std::function<void()>& camera_done = nullptr,
                                      std::vector<cv::Mat>* masks = nullptr);

// The parts of keying one camera of one frame (KeySessionFrame runs them for every camera):
// the file source (the image as frames/ holds it, its header checked against the rig first), the
// keying in memory (the silhouette into *mask, the record; warning once per sentence), and the file
// sink (the mask, the preview on preview frames, the comparison with the true silhouette).
FrameImage ReadCameraImage(const Session& session, int camera, int frame);
KeyedCameraFrame KeyCameraImage(const KeySessionPlan& plan, std::size_t plan_camera, int frame, const FrameImage& image,
                                KeyScratch* scratch, const std::function<void(const std::string&)>& warning,
                                cv::Mat* mask, double* keying_seconds);
void WriteCameraOutputs(const SessionLayout& layout, const KeySessionPlan& plan, std::size_t plan_camera, int frame,
                        const cv::Mat& image, const cv::Mat& mask, KeyedCameraFrame* out, std::vector<std::string>* files);

// The report (keying.json), evaluation totals and key_options.json from the frames' results, one per
// plan frame in frame order. seconds is left 0 (the caller knows the wall time).
KeySessionResult FinishKeySession(const Session& session, const KeySessionPlan& plan,
                                  const std::vector<KeySessionFrameResult>& frames);

// Builds the per-camera model (CameraModelBuild above) from a session's clean plate (chroma-only
// with a warning when it has none), auto-tuned with `tune_frames` frames when `auto_tune`.
// stats_out, when given, receives the clean-plate statistics the model was built from.
CameraModelBuild BuildCameraModel(const Session& session, int camera, const KeySessionOptions& options,
                                  CleanPlateStats* stats_out = nullptr);

}  // namespace hullcap::keying
