// The key stage (session/frame_stage.h): per frame every camera's silhouette (and the preview
// frames' overlays) exactly as KeySession writes them, and at the end silhouettes/keying.json and
// key_options.json from the frames' records in frame order. `hullcap key`, `hullcap batch --stages
// key` run it; the live studio calls Key() on a frameset in memory and hands Silhouettes() on.
#pragma once

#include "capture/keying/key_session.h"
#include "session/frame_stage.h"
#include "session/frameset.h"
#include "session/silhouette_set.h"

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace hullcap {
class Session;
}

namespace hullcap::keying {

// One frameset keyed in memory: the plan cameras' records and silhouettes.
struct KeyedFrameset {
  KeySessionFrameResult result;  // per plan camera: flags, foreground fraction, warnings (no files)
  std::vector<cv::Mat> masks;    // per plan camera, CV_8UC1 255 = foreground; empty for a missing image
};

class KeyStage final : public FrameStage {
 public:
  // Builds the plan (the per-camera models: PlanKeySession; `models` may provide them, e.g. built
  // once for a whole MPI job). warning receives the sentences of the frames this process keys
  // (serialised). Throws InputError as PlanKeySession does.
  KeyStage(std::shared_ptr<const Session> session, const KeySessionOptions& options,
           const CameraModelProvider& models = nullptr, std::function<void(const std::string&)> warning = nullptr,
           StageIo io = StageIo::kFiles);

  // In memory: keys every plan camera of a frameset (rig order, as Frameset holds it), cameras in
  // parallel. Writes nothing.
  KeyedFrameset Key(const Frameset& frameset) const;
  // The file source: the plan cameras' images of a frame from frames/ (the others left empty).
  Frameset ReadFrameset(int frame) const;
  // The hand-off to carving: per rig camera the silhouette, or why it is unknown (as the carver
  // would read it back from silhouettes/ and keying.json).
  SilhouetteSet Silhouettes(const KeyedFrameset& keyed) const;

  // FrameStage
  std::string name() const override { return "key"; }
  const std::vector<int>& frames() const override { return frames_; }
  std::string base_dir() const override;
  std::string records_dir() const override;
  std::vector<std::string> output_dirs() const override;
  FrameInputs Inputs(int frame) const override;
  FrameOutcome Run(int frame) const override;
  // Run(frame), keeping the frame's silhouettes and records in *kept for a stage that carves them next
  // (hullcap batch chains the stages in memory).
  FrameOutcome RunFrame(int frame, KeyedFrameset* kept) const;
  void Finish(const std::vector<FrameRecord>& records) override;

  const KeySessionPlan& plan() const { return *plan_; }
  // After Finish: the session's figures (seconds left 0).
  const KeySessionResult& result() const { return result_; }

 private:
  std::shared_ptr<const Session> session_;
  std::shared_ptr<const KeySessionPlan> plan_;
  StageIo io_;
  std::function<void(const std::string&)> warning_;
  std::string plan_digest_;
  std::vector<int> frames_;
  KeySessionResult result_;
};

}  // namespace hullcap::keying
