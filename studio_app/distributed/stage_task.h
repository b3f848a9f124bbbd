// The one adapter between the stage interface (session/frame_stage.h) and the frame runner
// (frame_runner.h): any FrameStage runs in one process, over MPI ranks and with resume, its
// fingerprint being exactly the inputs the stage lists. The stage must outlive the run.
#pragma once

#include "session/frame_stage.h"
#include "studio_app/distributed/frame_runner.h"
#include "studio_app/distributed/frame_task.h"

#include <memory>

namespace hullcap::distributed {

// The fingerprint of a frame's inputs: the values and files in the stage's order (common/fingerprint.h).
std::string InputsDigest(const std::string& base_dir, const FrameInputs& inputs);

FrameTask StageTask(std::shared_ptr<FrameStage> stage);
TaskFrames StageTaskFrames(std::shared_ptr<FrameStage> stage);

}  // namespace hullcap::distributed
