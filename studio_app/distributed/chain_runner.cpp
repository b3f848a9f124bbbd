#include "studio_app/distributed/chain_runner.h"

#include "common/disk_full_error.h"
#include "common/input_error.h"
#include "studio_app/distributed/thread_limit.h"
#include "studio_app/distributed/unit_executor.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>

#include <chrono>
#include <memory>

namespace hullcap::distributed {

namespace {
bool Done(const FrameRecord& r) { return r.status == FrameStatus::kOk || r.status == FrameStatus::kFlagged; }

std::string StageList(const ChainedTasks& chain) {
  std::string out;
  for (const auto& step : chain.steps) out += (out.empty() ? "" : ", ") + step.at(0).task.stage;
  return out;
}
}  // namespace

std::vector<RunSummary> RunChainedTasks(const ChainedTasks& chain, const RunOptions& options) {
  if (const std::string why = options.Check(); !why.empty()) throw InputError("run options: " + why);
  if (chain.steps.empty() || chain.steps[0].empty()) throw InputError("a chain of stages needs a stage and a session");
  const std::size_t steps = chain.steps.size();
  for (const auto& step : chain.steps) {
    if (step.size() != chain.steps[0].size())
      throw InputError("the chained stages " + StageList(chain) + " do not run over the same sessions");
    for (std::size_t s = 0; s < step.size(); ++s) {
      if (!step[s].task.run) throw InputError("the " + step[s].task.stage + " stage has no per-frame function");
      if (step[s].frames != chain.steps[0][s].frames)
        throw InputError("the chained stages " + StageList(chain) + " do not compute the same frames of session " +
                         step[s].task.base_dir + "; run them one after another");
    }
  }
  const LaunchInfo launch = DetectLaunch();
  if (options.mpi == MpiMode::kOn || (options.mpi == MpiMode::kAuto && launch.under_mpi))
    throw InputError("the stages " + StageList(chain) + " are chained in one process only; under MPI run them one "
                     "after another");

  const auto t0 = std::chrono::steady_clock::now();
  ThreadLimit limit(options.threads_per_rank);
  std::vector<RankStats> stats(steps);
  std::vector<std::unique_ptr<UnitExecutor>> exec;
  for (std::size_t j = 0; j < steps; ++j) {
    stats[j].host = HostName();
    stats[j].threads = options.threads_per_rank;
    exec.push_back(std::make_unique<UnitExecutor>(chain.steps[j], options, &stats[j]));
  }
  const std::vector<WorkUnit>& units = exec[0]->units();  // the same (session, frame) pairs in every step
  const int n = int(units.size());
  std::vector<std::vector<FrameRecord>> records(steps, std::vector<FrameRecord>(std::size_t(n)));
  const auto after = [&](std::size_t j, int i) {
    if (chain.after) chain.after(int(j), units[std::size_t(i)].task, units[std::size_t(i)].frame, records[j][std::size_t(i)]);
  };

  // Earlier results, step after step: a frame is computed from its first step without a valid one
  // (a step computed again rewrites what the later steps read, so they follow).
  std::vector<std::size_t> first_todo(std::size_t(n), steps);
  std::vector<int> todo;
  for (int i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < steps; ++j) {
      if (!exec[j]->CheckEarlier(i, &records[j][std::size_t(i)])) {
        first_todo[std::size_t(i)] = j;
        break;
      }
      after(j, i);
    }
    if (first_todo[std::size_t(i)] < steps) todo.push_back(i);
  }

  ProgressReporter progress(options, n, 1);
  progress.Start(n - int(todo.size()));
  const auto disk_full = [&] {
    for (const auto& e : exec)
      if (std::string full = e->disk_full(); !full.empty()) return full;
    return std::string();
  };
  // The rest of one frame's steps, in order; the worst outcome goes to the progress line.
  const auto compute = [&](int i) {
    FrameRecord worst;
    worst.status = FrameStatus::kOk;
    for (std::size_t j = first_todo[std::size_t(i)]; j < steps; ++j) {
      FrameRecord& rec = records[j][std::size_t(i)];
      const FrameRecord* before = j > first_todo[std::size_t(i)] ? &records[j - 1][std::size_t(i)] : nullptr;
      if ((before && !Done(*before)) || !disk_full().empty()) {
        rec = FrameRecord();
        rec.frame = units[std::size_t(i)].frame;
        rec.status = FrameStatus::kMissing;
        rec.computed = true;
      } else {
        rec = exec[j]->Compute(i);
      }
      after(j, i);
      if (rec.status == FrameStatus::kFailed || rec.status == FrameStatus::kMissing) worst.status = FrameStatus::kFailed;
      else if (rec.status == FrameStatus::kFlagged && worst.status == FrameStatus::kOk) worst.status = FrameStatus::kFlagged;
    }
    progress.Done(worst);
  };
  if (options.threads_per_rank == 1) {
    for (int i : todo) compute(i);
  } else {
    // Frames over the process' threads; each frame's stages use the threads inside too. Isolated, so
    // that a thread waiting inside a frame does not start another one (frames in flight <= threads).
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, todo.size(), 1),
        [&](const tbb::blocked_range<std::size_t>& r) {
          for (std::size_t k = r.begin(); k < r.end(); ++k) tbb::this_task_arena::isolate([&] { compute(todo[k]); });
        },
        tbb::simple_partitioner());
  }
  for (std::size_t j = 0; j < steps; ++j) stats[j].chunks = todo.empty() ? 0 : 1;
  if (const std::string full = disk_full(); !full.empty()) {
    int kept = 0;
    for (int i = 0; i < n; ++i) kept += Done(records[steps - 1][std::size_t(i)]);
    throw DiskFullError("the disk is full: " + full + ". The chained stages " + StageList(chain) + " stopped with " +
                        std::to_string(kept) + " of their " + std::to_string(n) +
                        " frames through every stage; they are kept. Free some space and run the same command again: "
                        "it does only what is not finished.");
  }
  // The summaries in stage order (a later stage's summary never depends on an earlier one's file).
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::vector<RunSummary> out(steps);
  for (std::size_t j = 0; j < steps; ++j) {
    const std::string error = FinishTasks(chain.steps[j], exec[j]->units(), std::move(records[j]), &out[j]);
    if (!error.empty()) throw InputError(error);
    stats[j].wall_seconds = wall;
    out[j].rank_stats = {stats[j]};
    out[j].wall_seconds = wall;
  }
  return out;
}

}  // namespace hullcap::distributed
