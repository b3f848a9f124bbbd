// The "carve" stage for the frame runner (frame_runner.h): per frame the visual hull, exactly as
// CarveSession computes it, and at the end <hulls>/carve.json and carve_options.json in CarveSession's
// layout, merged from the frames' entries in frame order. `hullcap carve` and `hullcap batch
// --stages carve` both run it.
#pragma once

#include "carve/session_carver.h"
#include "session/session.h"
#include "studio_app/distributed/frame_task.h"

#include <memory>
#include <string>
#include <vector>

namespace hullcap::distributed {

struct CarveStage {
  FrameTask task;
  std::vector<int> frames;  // the options' frame range
  // Filled by the task's finish (coordinator only): the figures of every frame with a result, as
  // CarveSession returns them (timings as recorded; seconds left 0).
  std::shared_ptr<SessionCarveResult> result = std::make_shared<SessionCarveResult>();
};

// Throws InputError for bad options, a session without silhouettes/, or a first frame outside it.
CarveStage MakeCarveStage(std::shared_ptr<const Session> session, const SessionCarveOptions& options);

// A frame's entry of carve.json read back into the figures SessionCarveResult::Summary() uses.
FrameCarveRecord CarveRecordFromJson(const std::string& json_text, const std::string& source);

}  // namespace hullcap::distributed
