// `hullcap batch` chains consecutive stages frame by frame (studio_app/distributed/chain_runner.h):
// key -> carve hands each frame's silhouettes over in memory, carve -> track its hull surface, so no
// stage reads back what the one before has just written. The files, the completion records and the
// summaries are the ones the stages write when run one after another.
#pragma once

#include "session/frame_stage.h"
#include "studio_app/distributed/chain_runner.h"

#include <memory>
#include <string>
#include <vector>

namespace hullcap {
class Session;
}

namespace hullcap::app {

// One stage of a batch built for each of its sessions (StageCommand::Make), in session order.
struct BuiltStage {
  std::string name;
  std::vector<std::shared_ptr<const Session>> sessions;
  std::vector<std::shared_ptr<FrameStage>> per_session;  // one per entry of `sessions`
};

// True when a `next` stage can take the frames of a `prev` stage in memory (key -> carve,
// carve -> track); only then is it worth building `next` before `prev` has run.
bool ChainableNames(const std::string& prev, const std::string& next);

// Why the built `next` cannot take the frames of `prev` in memory, a sentence naming the session
// ("" when it can): the stages compute other frames, key leaves cameras out, track reads its hulls
// from another folder or chains its own frames (--from-previous).
std::string ChainProblem(const BuiltStage& prev, const BuiltStage& next);

// The stages (each link free of ChainProblem) as chained tasks, with the hand-off between them.
distributed::ChainedTasks ChainTasks(const std::vector<BuiltStage>& stages);

}  // namespace hullcap::app
