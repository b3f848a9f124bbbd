// The track stage (session/frame_stage.h): per frame the body template fitted to the frame's hull
// (hierarchical_icp.h), its pose written to <session>/tracking/<frame>.json, and at the end the
// session's summary files (tracking.json, joints.csv, angles.csv, track_options.json) from the frames'
// records in frame order. `hullcap track`, `hullcap batch --stages track` and TrackSession run it;
// the live studio calls Track() on a hull in memory.
#pragma once

#include "icp/fit_workspace.h"
#include "icp/icp_model.h"
#include "icp/track_session.h"
#include "icp/tracking_io.h"
#include "session/frame_stage.h"
#include "skeleton/body_template.h"

#include <Eigen/Core>
#include <tbb/enumerable_thread_specific.h>

#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace hullcap {

class Session;

// One frame's hull surface as the tracker takes it: points with unit outward normals, world metres.
struct HullSurfaceFrame {
  int frame = 0;
  std::vector<Eigen::Vector3f> points, normals;
  std::string source;   // where it came from, relative to the session folder ("" when there is none)
  std::string problem;  // a sentence when there is no usable hull (the frame then fails)
  // The faces of the capture volume the hull reaches ("-x" .. "+z", the carver's touched_faces): the
  // performer was probably partly outside the volume there, which a frame that fits poorly names.
  std::vector<std::string> cut_faces;
};

class TrackStage final : public FrameStage {
 public:
  // Loads the template and prepares its model once. Throws InputError for bad options, an unreadable
  // template or a first frame outside the session. With options.from_previous the frames depend on
  // each other: Run() refuses (TrackSession runs them in order through Track()).
  TrackStage(std::shared_ptr<const Session> session, const std::string& template_path, const TrackOptions& options,
             StageIo io = StageIo::kFiles);

  // In memory: the fit of one frame's hull (from `start` when given); a hull with a problem is a
  // failed frame with that reason.
  // workspace: the calling thread's (FitFrame's buffers reused from frame to frame); null = a fresh one.
  TrackedFrame Track(const HullSurfaceFrame& hull, const BodyPose* start = nullptr,
                     FitWorkspace* workspace = nullptr) const;
  // The file source: <hulls>/<frame>_surface.ply, else the surface of <hulls>/<frame>.occ; the cut
  // faces from the carve summary (<hulls>/carve.json) when there is one.
  HullSurfaceFrame ReadHull(int frame) const;
  // The file sink: <tracking>/<frame>.json (atomically); returns its path.
  std::string WritePose(const TrackedFrame& frame) const;

  // FrameStage
  std::string name() const override { return "track"; }
  const std::vector<int>& frames() const override { return frames_; }
  std::string base_dir() const override;
  std::string records_dir() const override;
  std::vector<std::string> output_dirs() const override { return {out_dir_}; }
  FrameInputs Inputs(int frame) const override;
  FrameOutcome Run(int frame) const override;
  // Run() on a hull already in hand (hullcap batch hands over the one the carver has just written):
  // the fit, its pose file and the frame's outcome.
  FrameOutcome RunOn(const HullSurfaceFrame& hull) const;
  bool concurrent_frames() const override { return true; }  // FitFrame is single-threaded and pure
  void Finish(const std::vector<FrameRecord>& records) override;

  const IcpModel& model() const { return *model_; }
  const BodyTemplate& body() const { return *body_; }
  const TrackOptions& options() const { return options_; }
  const std::string& out_dir() const { return out_dir_; }
  // After Finish: every frame in frame order (frames without a result failed, with the reason).
  const TrackSessionResult& result() const { return result_; }
  // The whole session in this process (TrackSession): frames in parallel, or one after another from
  // the previous ok pose with options.from_previous; every pose file, track_options.json and the
  // summary written. progress(done, total) after each frame. Its seconds count from construction.
  TrackSessionResult TrackAll(const std::function<void(int, int)>& progress = nullptr) const;
  // The summary files from the frames in frame order; seconds: the run's wall-clock time.
  void WriteSummary(const std::vector<TrackedFrame>& frames, double seconds) const;

 private:
  std::shared_ptr<const Session> session_;
  std::string template_path_;
  TrackOptions options_;
  StageIo io_;
  std::string options_json_;
  std::shared_ptr<const BodyTemplate> body_;
  std::shared_ptr<const IcpModel> model_;
  std::string hull_dir_, out_dir_;
  std::vector<int> frames_;
  std::map<int, std::vector<std::string>> cut_faces_;  // from the carve summary, frames that reach the volume's faces
  std::chrono::steady_clock::time_point created_;
  // One fit workspace per thread that runs frames (Run is called from several threads at once).
  mutable tbb::enumerable_thread_specific<FitWorkspace> workspaces_;
  TrackSessionResult result_;
};

}  // namespace hullcap
