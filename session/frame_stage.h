// The one shape every per-frame pipeline stage has (key, carve, track, ...; docs/architecture.md,
// "Adding a stage"). A stage is built once per session from its options (the model part: plans,
// keyer models, the body template; read-only while frames run) and then computes frames
// independently, so any runner can drive it: a command in one process, `hullcap batch` over several
// sessions, MPI ranks, resume after a stop (studio_app/distributed/stage_task.h turns a FrameStage
// into the frame runner's task), and, through each stage's in-memory entry point, the live studio.
//
// The contract:
//   - Inputs(frame) lists, in order, everything the frame's result depends on: the options (and any
//     model built from files) as named values, and exactly the files Run(frame) reads. The runner
//     hashes them into the frame's fingerprint; when it changes, the frame is computed again. A
//     stage lists the files it reads from the same paths it reads them from (one function per stage
//     names them), so a newly read file cannot be left out of the fingerprint.
//   - Run(frame) reads those inputs, computes the frame (in memory: the stage's own Process-style
//     entry point) and writes every output file atomically (common/atomic_file.h), listing them in
//     the result. It is called from one thread at a time unless concurrent_frames(), and must not
//     depend on which other frames ran in this process.
//   - The frame's record (JSON) is what the stage's summary says about the frame: a deterministic
//     function of the inputs (no timings, hosts or ranks), serialised beside the stage's result type.
//   - Finish(records), once, on the coordinating process, merges the records in frame order into the
//     stage's summary files.
#pragma once

#include <string>
#include <vector>

namespace hullcap {

enum class FrameStatus {
  kOk,       // computed, outputs written
  kFlagged,  // an expected bad outcome (missing camera, empty silhouette, no convergence): outputs and
             // record written, the frame counts as done; the record says what went wrong
  kFailed,   // Run() threw (full disk, unreadable model): nothing recorded, the next run retries it
  kMissing,  // not computed in this run and no valid result from an earlier run (the run was stopped)
};
const char* ToString(FrameStatus status);

// What Run(frame) returns.
struct FrameOutcome {
  FrameStatus status = FrameStatus::kOk;  // kOk or kFlagged
  std::string record_json = "{}";         // one JSON value (compact or not); the frame's summary entry
  std::string message;                    // a sentence naming the frame when flagged
  std::vector<std::string> outputs;       // every file the frame wrote (absolute, or relative to base_dir)
};

// An output path for FrameOutcome::outputs: relative to base_dir when it lies in it (as a path that
// starts with base_dir), else absolute (a relative path would otherwise be read as relative to base_dir).
std::string OutputPath(const std::string& base_dir, const std::string& path);

// One frame's result as the runner assembles it, in frame order.
struct FrameRecord {
  int frame = 0;
  FrameStatus status = FrameStatus::kMissing;
  std::string record_json;  // from Run() (this run) or from the frame's completion record (an earlier run)
  std::string message;
  bool computed = false;    // computed in this run (false: valid from an earlier run, or missing)
};

// What a frame's result depends on, in order: named values and input files (by path; a missing file
// counts too, so that its appearance changes the fingerprint).
struct FrameInputs {
  struct Item {
    bool file = false;
    std::string name;   // a value's name ("options", "plan", ...); empty for a file
    std::string value;  // the value's text, or the file's path
  };
  std::vector<Item> items;
  FrameInputs& Value(const std::string& name, const std::string& value);
  FrameInputs& Value(const std::string& name, long long value);
  FrameInputs& File(const std::string& path);
};

// What a stage is built for: frames read from and written to the session's files (any runner, the
// default), or frames handed to it in memory (the live studio): then it checks and creates no
// folder and Run() refuses.
enum class StageIo { kFiles, kMemory };

class FrameStage {
 public:
  virtual ~FrameStage() = default;
  virtual std::string name() const = 0;               // "key", "carve", "track"; names it in messages
  virtual const std::vector<int>& frames() const = 0;  // the frames this stage computes, ascending
  virtual std::string base_dir() const = 0;           // the session folder; outputs are stored relative to it
  // Where the per-frame completion records go (session/session_layout.h: FrameRecordsDir), "" = none.
  virtual std::string records_dir() const = 0;
  // Folders the frames write into: swept of temporaries left by killed runs once every frame is done.
  virtual std::vector<std::string> output_dirs() const = 0;
  virtual FrameInputs Inputs(int frame) const = 0;
  virtual FrameOutcome Run(int frame) const = 0;
  // Run() may be called from several threads at once (single-threaded per-frame work, e.g. tracking).
  virtual bool concurrent_frames() const { return false; }
  virtual void Finish(const std::vector<FrameRecord>& records) = 0;
};

}  // namespace hullcap
