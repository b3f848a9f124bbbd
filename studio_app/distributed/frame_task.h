// One stage's per-frame work, as the frame runner (frame_runner.h) sees it. Frames are solved
// independently, so the runner may compute them in any order, in one process or spread over MPI
// ranks, and skip those whose outputs are already valid for the current inputs (resume).
//
// The contract a stage fulfils:
//   - run(frame) reads the frame's inputs from the (shared) session folder, writes every output of
//     the frame atomically (common/atomic_file.h) and lists them in the outcome. It is called from one
//     thread per process at a time, may use TBB inside, and must not depend on which other frames
//     ran in this process (any per-process state is read-only models built before the run).
//   - fingerprint(frame) names everything the frame's result depends on: the options and the input
//     files (Fingerprint in fingerprint.h hashes their sizes and modification times). When it
//     changes, the frame is computed again.
//   - The frame's record (a JSON value) is what the stage's summary file says about the frame; it
//     must be a deterministic function of the inputs (no timings, host names or ranks), so that a
//     distributed run writes the same bytes as a single process.
#pragma once

#include "session/frame_stage.h"

#include <functional>
#include <string>
#include <vector>

namespace hullcap::distributed {

// The frame statuses, outcomes and records are the stage interface's (session/frame_stage.h).
using hullcap::FrameOutcome;
using hullcap::FrameRecord;
using hullcap::FrameStatus;
using hullcap::OutputPath;

struct FrameTask {
  std::string stage;     // "key", "carve", "track", ...; names the task in messages and ledger entries
  std::string base_dir;  // the session folder; output paths are stored relative to it, so that nodes
                         // may mount the shared session folder at different paths
  std::string ledger_dir;  // one completion record per frame, <ledger_dir>/<frame, 6 digits>.json
                           // (frame_ledger.h); empty: no resume, every frame is computed
  // Folders the frames write into. After a run in which every frame is done, the coordinator removes
  // the temporary files ("<name>.tmp-<pid>", common/atomic_file.h) that processes killed mid-write
  // left there (the ledger folder is always swept). Never run two jobs on the same outputs at once.
  std::vector<std::string> output_dirs;
  std::function<std::string(int frame)> fingerprint;  // optional; empty = "" for every frame
  std::function<FrameOutcome(int frame)> run;         // required
  // run(frame) (and fingerprint) may be called from several threads at once. A single process then
  // computes the frames of a chunk in parallel over its threads, for a stage whose per-frame work is
  // single-threaded (tracking); under MPI each rank still computes one frame at a time.
  bool concurrent_frames = false;
  // Optional extra validity check of an earlier result (e.g. that an output parses); the ledger
  // already checks that the fingerprint matches and that every output has its recorded size and hash.
  std::function<bool(int frame, const FrameRecord& earlier)> is_valid;
  // Optional, called on the coordinator only, after every frame has a record (or is missing or
  // failed): merges the records, in frame order, into the stage's summary file.
  std::function<void(const std::vector<FrameRecord>& records)> finish;
};

}  // namespace hullcap::distributed
