// The "key" stage for the frame runner (frame_runner.h): per frame every camera's silhouette (and the
// preview frames' overlays) exactly as keying::KeySession writes them, and at the end
// silhouettes/keying.json and key_options.json (coordinator), from the frames' records in frame order.
// `hullcap key` and `hullcap batch --stages key` both run it.
#pragma once

#include "capture/keying/key_session.h"
#include "session/session.h"
#include "studio_app/distributed/frame_runner.h"
#include "studio_app/distributed/frame_task.h"

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace hullcap::distributed {

struct KeyStage {
  FrameTask task;
  std::vector<int> frames;                           // the plan's frames
  std::shared_ptr<const keying::KeySessionPlan> plan;  // built in this process (every rank)
  // Filled by the task's finish (coordinator only); seconds left 0.
  std::shared_ptr<keying::KeySessionResult> result = std::make_shared<keying::KeySessionResult>();
};

// Builds the plan (the per-camera models: PlanKeySession) and the task. warning receives the
// sentences of the frames this process keys (serialised); the plan's own warnings are in plan->warnings.
// When `run` makes RunFrames use MPI, every rank must call this with the same arguments: each camera's
// model is then built once, by one rank (cameras dealt out in turn, BuildOnceAndShare), and sent to
// the others (camera_model_wire.h), so the set-up no longer costs every rank the whole build; the
// models, and so every output byte, are the same as one process builds. Alone it builds every model
// here as PlanKeySession does. Throws InputError as PlanKeySession does (on every rank).
KeyStage MakeKeyStage(std::shared_ptr<const Session> session, const keying::KeySessionOptions& options,
                      std::function<void(const std::string&)> warning = nullptr, const RunOptions& run = {});

}  // namespace hullcap::distributed
