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

#include <functional>
#include <string>
#include <vector>

namespace hullcap::distributed {

enum class FrameStatus {
  kOk,       // computed, outputs written
  kFlagged,  // an expected bad outcome (missing camera, empty silhouette, no convergence): outputs and
             // record written, the frame counts as done; the record says what went wrong
  kFailed,   // run() threw (full disk, unreadable model): nothing recorded, the next run retries it
  kMissing,  // not computed in this run and no valid result from an earlier run (the run was stopped)
};
const char* ToString(FrameStatus status);

// What run(frame) returns.
struct FrameOutcome {
  FrameStatus status = FrameStatus::kOk;  // kOk or kFlagged
  std::string record_json = "{}";         // one JSON value (compact or not); the frame's summary entry
  std::string message;                    // a sentence naming the frame when flagged
  std::vector<std::string> outputs;       // every file the frame wrote (absolute, or relative to base_dir)
};

// An output path for FrameOutcome::outputs: relative to base_dir when it lies in it (as a path that
// starts with base_dir), else absolute (a relative path would otherwise be read as relative to base_dir).
std::string OutputPath(const std::string& base_dir, const std::string& path);

// One frame's result as assembled by the coordinator, in frame order.
struct FrameRecord {
  int frame = 0;
  FrameStatus status = FrameStatus::kMissing;
  std::string record_json;  // from run() (this run) or from the frame's ledger entry (an earlier run)
  std::string message;
  bool computed = false;    // computed in this run (false: valid from an earlier run, or missing)
};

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
