#include "studio_app/distributed/stage_task.h"

#include "common/fingerprint.h"

namespace hullcap::distributed {

std::string InputsDigest(const std::string& base_dir, const FrameInputs& inputs) {
  Fingerprint fp(base_dir);
  for (const FrameInputs::Item& item : inputs.items) {
    if (item.file) fp.AddFile(item.value);
    else fp.Add(item.name, item.value);
  }
  return fp.Digest();
}

FrameTask StageTask(std::shared_ptr<FrameStage> stage) {
  FrameTask task;
  task.stage = stage->name();
  task.base_dir = stage->base_dir();
  task.ledger_dir = stage->records_dir();
  task.output_dirs = stage->output_dirs();
  task.concurrent_frames = stage->concurrent_frames();
  task.fingerprint = [stage](int frame) { return InputsDigest(stage->base_dir(), stage->Inputs(frame)); };
  task.run = [stage](int frame) { return stage->Run(frame); };
  task.finish = [stage](const std::vector<FrameRecord>& records) { stage->Finish(records); };
  return task;
}

TaskFrames StageTaskFrames(std::shared_ptr<FrameStage> stage) {
  const std::vector<int> frames = stage->frames();
  return TaskFrames{StageTask(std::move(stage)), frames};
}

}  // namespace hullcap::distributed
