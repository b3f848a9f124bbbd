// The frame-parallel runner: computes the frames of one or more stage tasks (frame_task.h) that do
// not yet have a valid result, in one process or spread over the ranks of an MPI job, and assembles
// the per-frame records in frame order for each task's summary.
//
// Launched by `mpirun` / `srun` (and built with HULLCAP_WITH_MPI), every rank runs the same command
// and calls RunFrames with the same tasks and frames:
//   1. every rank checks a strided share of the frames' earlier results (frame_ledger.h); rank 0
//      gathers them and lists the frames to compute;
//   2. rank 0 coordinates (in a thread of its own) and hands out chunks of frames on request
//      (frame_schedule.h); it also computes frames unless coordinator_works is false; the workers ask
//      for their next chunk while computing the current one, so no one waits for a reply;
//   3. the rank that computed a frame writes its outputs and then its frame record; it sends the record
//      to rank 0, which calls each task's finish() with all records in frame order.
// Without mpirun the same call runs every frame in this process, in frame order.
//
// Each rank is limited to threads_per_rank TBB (and OpenCV) threads during the run; by default the
// cores of a node are shared among the ranks on it (one thread each with 2 ranks on 2 cores).
//
// Waiting never spins: MPI requests are polled with short sleeps, so an idle coordinator or a worker
// waiting at the end leaves the cores to the ranks that compute.
#pragma once

#include "studio_app/distributed/frame_task.h"

#include <functional>
#include <string>
#include <vector>

namespace hullcap::distributed {

enum class MpiMode {
  kAuto,  // use MPI when the process was launched by mpirun/srun (the environment says so)
  kOn,    // always initialise MPI (a singleton when not launched by mpirun)
  kOff,   // never; under mpirun every rank would then compute every frame, so only use it alone
};
// "auto", "on", "off"; throws InputError naming the value.
MpiMode ParseMpiMode(const std::string& text);

struct RunOptions {
  MpiMode mpi = MpiMode::kAuto;
  int chunk_frames = 0;          // frames per chunk; 0 = guided (large first, single frames last)
  int max_chunk_frames = 32;     // upper bound of a guided chunk, >= 1
  bool coordinator_works = true; // rank 0 computes frames besides coordinating
  bool prefetch = true;          // a worker asks for its next chunk while computing the current one
  int threads_per_rank = 0;      // TBB/OpenCV threads per process during the run; 0 = the node's cores
                                 // divided among its ranks (unlimited when alone), >= 0
  bool recompute = false;        // ignore earlier results: compute every frame again
  bool recompute_flagged = false;  // compute again the frames an earlier run flagged
  double progress_seconds = 10;  // at most one progress line per this many seconds; <= 0: none
  // Receives progress lines (coordinator only); default: standard error.
  std::function<void(const std::string& line)> log;
  // Coordinator only, serialised: (frames computed so far, frames to compute) at the start and after
  // every computed frame of any rank, whatever progress_seconds says (for a progress bar).
  std::function<void(int done, int total)> on_progress;
  std::string Check() const;     // empty when valid, else a sentence naming the field
};

// Where and how this process was launched, read from the environment without initialising MPI.
struct LaunchInfo {
  bool under_mpi = false;  // launched by mpirun, mpiexec or srun with PMI/PMIx
  int rank = 0;            // this process' rank (0 when not under MPI)
  int size = 1;            // ranks of the job; 0 when launched by MPI but the environment does not say
};
LaunchInfo DetectLaunch();
bool BuiltWithMpi();
// True in the process that prints summaries and writes merged files: rank 0, or the only process.
bool IsCoordinatorProcess(MpiMode mode = MpiMode::kAuto);

struct RankStats {
  int rank = 0;
  std::string host;
  int threads = 0;             // TBB threads allowed during the run (0 = unlimited)
  int frames_computed = 0;
  int frames_checked = 0;      // earlier results this rank validated
  int chunks = 0;
  double compute_seconds = 0;  // inside the stages' run()
  double check_seconds = 0;    // validating earlier results
  double record_seconds = 0;   // fingerprints, hashing outputs, writing frame records
  double wait_seconds = 0;     // waiting for a chunk, for the other ranks, at the end
  double wall_seconds = 0;     // the whole RunFrames call
  double overhead_seconds() const { return wall_seconds - compute_seconds; }
};

struct TaskSummary {
  std::string stage;
  std::vector<FrameRecord> records;  // in the order of the frames given (coordinator only)
  int computed = 0;   // computed in this run (ok or flagged)
  int reused = 0;     // valid from an earlier run
  int flagged = 0;    // flagged, this run or earlier
  int failed = 0;     // run() threw; retried by the next run
  int missing = 0;    // no result (the run was stopped)
  std::vector<std::string> problems;  // one sentence per failed frame (at most a few dozen)
  std::string Summary() const;        // "carve: 600 frames, 95 computed, ..." and the problems
};

struct RunSummary {
  bool coordinator = true;   // this process is rank 0 (or alone); only it has records and all stats
  bool used_mpi = false;
  int ranks = 1;
  std::vector<TaskSummary> tasks;
  std::vector<RankStats> rank_stats;  // coordinator: every rank, by rank; others: their own
  double wall_seconds = 0;
  bool complete() const;      // every frame of every task is ok or flagged
  std::string Summary() const;  // a few lines: per task counts, then RanksSummary()
  std::string RanksSummary() const;  // ranks, wall time, and per rank figures when there are several
  std::string StatsJson() const;  // the figures as JSON (for benchmarks and logs; not deterministic)
};

// Throws InputError for bad options or a task without run(). Frames failing in run() are failed
// records, never exceptions. Under MPI every rank must call it with the same tasks and frames; an
// internal error on one rank aborts the whole job (MPI_Abort) rather than leaving the others waiting.
struct TaskFrames {
  FrameTask task;
  std::vector<int> frames;
};
RunSummary RunFrameTasks(const std::vector<TaskFrames>& tasks, const RunOptions& options = {});
RunSummary RunFrames(const FrameTask& task, const std::vector<int>& frames, const RunOptions& options = {});

}  // namespace hullcap::distributed
