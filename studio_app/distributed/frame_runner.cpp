#include "studio_app/distributed/frame_runner.h"

#include "common/disk_full_error.h"
#include "common/input_error.h"
#ifdef HULLCAP_HAVE_MPI
#include "studio_app/distributed/mpi_frame_runner.h"
#endif
#include "studio_app/distributed/thread_limit.h"
#include "studio_app/distributed/unit_executor.h"

#include <nlohmann/json.hpp>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>

#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <sstream>

namespace hullcap::distributed {

namespace {
const char* Env(const char* name) {
  const char* v = std::getenv(name);
  return v && *v ? v : nullptr;
}

// Single process: check every frame, then compute the missing ones in frame order.
RunSummary RunAlone(const std::vector<TaskFrames>& tasks, const RunOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  RunSummary summary;
  RankStats stats;
  stats.host = HostName();
  stats.threads = options.threads_per_rank;
  ThreadLimit limit(options.threads_per_rank);
  UnitExecutor exec(tasks, options, &stats);
  const int n = int(exec.units().size());
  std::vector<FrameRecord> records(n);
  std::vector<int> todo;
  for (int i = 0; i < n; ++i)
    if (!exec.CheckEarlier(i, &records[i])) todo.push_back(i);
  ProgressReporter progress(options, n, 1);
  progress.Start(n - int(todo.size()));
  const bool concurrent = options.threads_per_rank != 1 &&
                          std::all_of(tasks.begin(), tasks.end(), [](const TaskFrames& t) { return t.task.concurrent_frames; });
  if (concurrent) {
    // Single-threaded per-frame work: frames over the process' threads (results land in their slots,
    // so the summary is the same as in frame order).
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, todo.size(), 1), [&](const tbb::blocked_range<std::size_t>& r) {
      for (std::size_t k = r.begin(); k < r.end(); ++k) {
        const int i = todo[k];
        records[i] = exec.Compute(i);
        progress.Done(records[i]);
      }
    });
  } else {
    for (int i : todo) {
      records[i] = exec.Compute(i);
      progress.Done(records[i]);
    }
  }
  stats.chunks = todo.empty() ? 0 : 1;
  if (const std::string full = exec.disk_full(); !full.empty()) {
    // The summaries are left as they were: they are written once every frame is there.
    int kept = 0;
    for (const FrameRecord& r : records) kept += r.status == FrameStatus::kOk || r.status == FrameStatus::kFlagged;
    std::string stages;
    for (const TaskFrames& t : tasks) stages += (stages.empty() ? "" : " and ") + t.task.stage;
    throw DiskFullError("the disk is full: " + full + ". The " + stages + " stage stopped with " +
                        std::to_string(kept) + " of its " + std::to_string(n) +
                        " frames finished; they are kept. Free some space and run the same command again: it "
                        "does only the frames that are not finished.");
  }
  const std::string error = FinishTasks(tasks, exec.units(), std::move(records), &summary);
  stats.wall_seconds = SecondsSince(t0);
  summary.rank_stats = {stats};
  summary.wall_seconds = stats.wall_seconds;
  if (!error.empty()) throw InputError(error);
  return summary;
}
}  // namespace

MpiMode ParseMpiMode(const std::string& text) {
  if (text == "auto") return MpiMode::kAuto;
  if (text == "on") return MpiMode::kOn;
  if (text == "off") return MpiMode::kOff;
  throw InputError("--mpi must be auto, on or off, not '" + text + "'");
}

std::string RunOptions::Check() const {
  if (chunk_frames < 0) return "chunk_frames must be >= 0 (0 = guided), not " + std::to_string(chunk_frames);
  if (max_chunk_frames < 1) return "max_chunk_frames must be >= 1, not " + std::to_string(max_chunk_frames);
  if (threads_per_rank < 0) return "threads_per_rank must be >= 0 (0 = automatic), not " + std::to_string(threads_per_rank);
  return "";
}

LaunchInfo DetectLaunch() {
  LaunchInfo info;
  // Open MPI's mpirun; PMIx (srun --mpi=pmix, Open MPI 5, PRRTE); PMI-1/2 (MPICH's hydra, srun --mpi=pmi2).
  for (const char* var : {"OMPI_COMM_WORLD_RANK", "PMIX_RANK", "PMI_RANK"}) {
    if (const char* v = Env(var)) {
      info.under_mpi = true;
      info.rank = std::atoi(v);
      break;
    }
  }
  if (info.under_mpi) {
    info.size = 0;
    for (const char* var : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "SLURM_NTASKS"})
      if (const char* v = Env(var)) {
        info.size = std::atoi(v);
        break;
      }
  }
  return info;
}

bool BuiltWithMpi() {
#ifdef HULLCAP_HAVE_MPI
  return true;
#else
  return false;
#endif
}

bool IsCoordinatorProcess(MpiMode mode) {
  if (mode == MpiMode::kOff) return true;
  return DetectLaunch().rank == 0;
}

bool RunSummary::complete() const {
  for (const TaskSummary& t : tasks)
    if (t.failed > 0 || t.missing > 0) return false;
  return true;
}

std::string TaskSummary::Summary() const {
  std::ostringstream out;
  const int total = computed + reused + failed + missing;
  out << stage << ": " << total << " frame" << (total == 1 ? "" : "s") << ", " << computed << " computed, " << reused
      << " valid from an earlier run, " << flagged << " flagged";
  if (failed) out << ", " << failed << " FAILED";
  if (missing) out << ", " << missing << " missing";
  out << "\n";
  for (const std::string& p : problems) out << "  " << p << "\n";
  return out.str();
}

std::string RunSummary::Summary() const {
  std::string out;
  for (const TaskSummary& t : tasks) out += t.Summary();
  return out + RanksSummary();
}

std::string RunSummary::RanksSummary() const {
  std::ostringstream out;
  char buf[256];
  std::snprintf(buf, sizeof buf, "%d rank%s%s, %.2f s\n", ranks, ranks == 1 ? "" : "s", used_mpi ? " (MPI)" : "",
                wall_seconds);
  out << buf;
  if (rank_stats.size() > 1) {
    for (const RankStats& s : rank_stats) {
      std::snprintf(buf, sizeof buf,
                    "  rank %d on %s: %d frames computed, %d checked, %d chunks; compute %.2f s, overhead %.2f s "
                    "(records %.3f s, waiting %.3f s)\n",
                    s.rank, s.host.c_str(), s.frames_computed, s.frames_checked, s.chunks, s.compute_seconds,
                    s.overhead_seconds(), s.record_seconds, s.wait_seconds);
      out << buf;
    }
  }
  return out.str();
}

std::string RunSummary::StatsJson() const {
  nlohmann::json j;
  j["ranks"] = ranks;
  j["used_mpi"] = used_mpi;
  j["wall_seconds"] = wall_seconds;
  nlohmann::json ts = nlohmann::json::array();
  for (const TaskSummary& t : tasks)
    ts.push_back({{"stage", t.stage}, {"frames", t.records.size()}, {"computed", t.computed}, {"reused", t.reused},
                  {"flagged", t.flagged}, {"failed", t.failed}, {"missing", t.missing}});
  j["tasks"] = ts;
  nlohmann::json rs = nlohmann::json::array();
  for (const RankStats& s : rank_stats)
    rs.push_back({{"rank", s.rank}, {"host", s.host}, {"threads", s.threads}, {"frames_computed", s.frames_computed},
                  {"frames_checked", s.frames_checked}, {"chunks", s.chunks}, {"compute_seconds", s.compute_seconds},
                  {"check_seconds", s.check_seconds}, {"record_seconds", s.record_seconds},
                  {"wait_seconds", s.wait_seconds}, {"wall_seconds", s.wall_seconds},
                  {"overhead_seconds", s.overhead_seconds()}});
  j["rank_stats"] = rs;
  return j.dump(1) + "\n";
}

RunSummary RunFrameTasks(const std::vector<TaskFrames>& tasks, const RunOptions& options) {
  if (const std::string why = options.Check(); !why.empty()) throw InputError("run options: " + why);
  for (const TaskFrames& t : tasks) {
    if (!t.task.run) throw InputError("the " + t.task.stage + " stage has no per-frame function");
    if (t.task.stage.empty()) throw InputError("a frame task has no stage name");
  }
  const LaunchInfo launch = DetectLaunch();
  const bool want_mpi = options.mpi == MpiMode::kOn || (options.mpi == MpiMode::kAuto && launch.under_mpi);
#ifdef HULLCAP_HAVE_MPI
  if (want_mpi) return RunFrameTasksWithMpi(tasks, options);
#endif
  if (want_mpi && launch.under_mpi && launch.rank != 0) {
    // Without MPI every rank would compute every frame; leave the work to rank 0.
    std::cerr << "hullcap: built without MPI (HULLCAP_WITH_MPI=OFF): rank " << launch.rank
              << " leaves every frame to rank 0\n";
    RunSummary idle;
    idle.coordinator = false;
    return idle;
  }
  if (want_mpi && options.mpi == MpiMode::kOn)
    throw InputError("--mpi on: this hullcap was built without MPI (configure with -DHULLCAP_WITH_MPI=ON)");
  return RunAlone(tasks, options);
}

RunSummary RunFrames(const FrameTask& task, const std::vector<int>& frames, const RunOptions& options) {
  return RunFrameTasks({TaskFrames{task, frames}}, options);
}

}  // namespace hullcap::distributed
