// Several stages chained frame by frame in one process (`hullcap batch --stages key,carve,track`):
// each frame goes through the stages one after another before the next frame is taken, frames in
// parallel over the process' threads, so a stage hands its frame to the next in memory instead of
// the next stage reading back the files just written. Each stage keeps everything the frame
// runner gives it (frame_runner.h): its completion records (a frame valid from an earlier run is
// skipped, the same command again finishes a stopped run), every output written atomically, its
// summary from its records in frame order once every frame is done.
//
// A frame's stage runs once the stage before it has a result for the frame (computed, or valid
// from an earlier run); when the stage before failed or did not run, the frame is not computed in
// the later stages (they retry it in the next run). Single process only: the caller runs the stages
// one after another under MPI.
#pragma once

#include "studio_app/distributed/frame_runner.h"

#include <functional>
#include <vector>

namespace hullcap::distributed {

struct ChainedTasks {
  // steps[j][s]: stage j of session s. Every step lists the same sessions with the same frames.
  std::vector<std::vector<TaskFrames>> steps;
  // Optional, after each step of each frame (computed, valid from an earlier run, failed or not
  // computed), before the next step of that frame: lets the stages pass the frame on (e.g. what
  // the earlier record says) and free what they kept for it. Called from several threads at once,
  // never twice at the same time for one frame of one session.
  std::function<void(int step, int session, int frame, const FrameRecord& record)> after;
};

// One summary per step, in order (each with one task per session); throws InputError for bad
// options, steps that do not list the same frames, or a summary that could not be written; throws
// DiskFullError as RunFrameTasks does.
std::vector<RunSummary> RunChainedTasks(const ChainedTasks& chain, const RunOptions& options = {});

}  // namespace hullcap::distributed
