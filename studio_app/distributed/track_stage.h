// The "track" stage for the frame runner (frame_runner.h): per frame TrackFrame (read the hull, fit
// the template from the frame alone, write tracking/<frame>.json atomically), and at the end the
// summary files as TrackSession writes them (tracking.json, joints.csv, angles.csv,
// track_options.json), from the frames' records in frame order (coordinator). `hullcap track` and
// `hullcap batch --stages track --template T` both run it. A frame's record keeps the fit's figures and
// pose at full precision, so the summary from records equals the one from the live results.
#pragma once

#include "icp/track_session.h"
#include "session/session.h"
#include "studio_app/distributed/frame_task.h"

#include <memory>
#include <string>
#include <vector>

namespace hullcap::distributed {

struct TrackStage {
  FrameTask task;
  std::vector<int> frames;  // the options' frame range
  // Filled by the task's finish (coordinator only): every frame in order (a frame the run did not
  // finish is failed, with the reason), the counts and the wall time since MakeTrackStage.
  std::shared_ptr<TrackSessionResult> result = std::make_shared<TrackSessionResult>();
};

// Loads the template and prepares the fitting model (every rank). Throws InputError for bad options,
// an unreadable template, a first frame outside the session, or options.from_previous (its frames
// depend on each other: TrackSession runs them in one process).
TrackStage MakeTrackStage(std::shared_ptr<const Session> session, const std::string& template_path,
                          const TrackOptions& options);

// A frame's record: the fit's status, reason, figures, pose and joint placements (full precision).
std::string TrackedFrameRecordJson(const TrackedFrame& frame);
TrackedFrame TrackedFrameFromRecord(const std::string& json_text, const std::string& source);

}  // namespace hullcap::distributed
