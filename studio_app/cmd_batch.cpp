// hullcap batch SESSION...: runs per-frame stages over several sessions with the frame runner
// (docs/distributed.md). Under `mpirun` / `srun` the frames of all sessions are pooled and spread over
// the ranks, stage after stage; alone it runs them in this process, consecutive key, carve and track
// chained frame by frame in memory (stage_chain.h). Frames already done (valid for the current inputs
// and options) are skipped, so a stopped batch is finished by running the same command again.
#include "studio_app/commands.h"

#include "common/atomic_file.h"
#include "common/input_error.h"
#include "session/session.h"
#include "studio_app/distributed/chain_runner.h"
#include "studio_app/distributed/frame_runner.h"
#include "studio_app/distributed/run_options_cli.h"
#include "studio_app/distributed/shared_work.h"
#include "studio_app/distributed/stage_task.h"
#include "studio_app/stage_chain.h"
#include "studio_app/stage_registry.h"

#include <cstdio>
#include <cstdlib>  // defines __GLIBC__ on glibc
#include <functional>
#include <iostream>
#include <map>
#include <memory>
#include <set>
#include <sstream>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace hullcap::app {

namespace {

struct BatchArgs {
  std::vector<std::string> sessions;
  std::vector<std::string> stages{"digest"};
  std::string stats_file;
  bool quiet = false;
  bool no_chain = false;
  distributed::RunFlags run;
  // Every registered stage's options (stage_registry.h), by stage name.
  std::map<std::string, std::shared_ptr<StageCommand>> stage_cli;
};

// Chained frames are in flight on several threads at once, each allocating in its own glibc arena,
// which gives the pages of a frame's freed buffers back to the system and faults them in again for
// the next frame (three times the page faults of the stages run one after another, a tenth more CPU).
// Each arena keeps 64 MB at its top instead (common/heap_reuse.h keeps the main heap's).
void KeepThreadHeapsForReuse() {
#if defined(__GLIBC__)
  mallopt(M_TOP_PAD, 64 * 1024 * 1024);
#endif
}

// Each stage built for every session, in session order.
BuiltStage Build(const BatchArgs& a, const std::string& stage, const std::vector<std::shared_ptr<const Session>>& sessions,
                 const distributed::RunOptions& ro) {
  BuiltStage b;
  b.name = stage;
  b.sessions = sessions;
  for (const auto& s : sessions) b.per_session.push_back(a.stage_cli.at(stage)->Make(s, ro, nullptr));
  return b;
}

void RunBatch(const BatchArgs& a) {
  distributed::RunOptions ro = distributed::ApplyRunFlags(a.run);
  if (a.quiet) ro.progress_seconds = 0;
  const bool coordinator = distributed::IsCoordinatorProcess(ro.mpi);
  if (a.stages.empty()) throw InputError("--stages: name at least one stage (" + StageNames() + ")");
  for (const std::string& stage : a.stages)
    if (!a.stage_cli.count(stage))
      throw InputError("--stages: unknown stage '" + stage + "' (the batch runs: " + StageNames() + ")");

  std::vector<std::shared_ptr<const Session>> sessions;
  for (const std::string& dir : a.sessions) sessions.push_back(std::make_shared<const Session>(Session::Open(dir)));
  // Under MPI the frames of each stage are spread over the ranks, stage after stage.
  const bool chain = !a.no_chain && !distributed::UsesMpi(ro) && !distributed::DetectLaunch().under_mpi;
  const char* plural = sessions.size() == 1 ? "" : "s";

  std::ostringstream stats;
  bool complete = true;
  const auto print = [&](const distributed::RunSummary& r) {
    complete = complete && r.complete();
    if (!r.coordinator) return;
    for (std::size_t i = 0; i < r.tasks.size(); ++i)
      std::printf("  %s: %s", sessions[i]->dir().c_str(), r.tasks[i].Summary().c_str());
    stats << (stats.tellp() > 0 ? "," : "[") << r.StatsJson();
  };
  // Consecutive stages that take each other's frames in memory run as one chain (stage_chain.h);
  // the others stage after stage (a stage reads what the one before wrote). The frames of all
  // sessions in one run.
  for (std::size_t i = 0; i < a.stages.size();) {
    std::vector<BuiltStage> group{Build(a, a.stages[i], sessions, ro)};
    std::size_t next = i + 1;
    for (; chain && next < a.stages.size() && ChainableNames(a.stages[next - 1], a.stages[next]); ++next) {
      BuiltStage b = Build(a, a.stages[next], sessions, ro);
      if (const std::string why = ChainProblem(group.back(), b); !why.empty()) {
        // Built again once the group has run: it reads what the group writes.
        if (coordinator && !a.quiet) std::printf("batch: %s runs after %s, not chained: %s\n", b.name.c_str(),
                                                 group.back().name.c_str(), why.c_str());
        break;
      }
      group.push_back(std::move(b));
    }
    if (group.size() == 1) {
      std::vector<distributed::TaskFrames> tasks;
      for (const auto& st : group[0].per_session) tasks.push_back(distributed::StageTaskFrames(st));
      if (coordinator && !a.quiet) {
        std::printf("batch: %s over %zu session%s\n", group[0].name.c_str(), sessions.size(), plural);
        std::fflush(stdout);
      }
      const distributed::RunSummary r = distributed::RunFrameTasks(tasks, ro);
      print(r);
      if (r.coordinator) std::printf("%s", r.RanksSummary().c_str());
    } else {
      std::string names;
      for (const BuiltStage& b : group) names += (names.empty() ? "" : ", ") + b.name;
      if (!a.quiet) {
        std::printf("batch: %s chained over %zu session%s (each frame through the stages in memory)\n", names.c_str(),
                    sessions.size(), plural);
        std::fflush(stdout);
      }
      KeepThreadHeapsForReuse();
      const std::vector<distributed::RunSummary> rs = distributed::RunChainedTasks(ChainTasks(group), ro);
      for (const distributed::RunSummary& r : rs) print(r);
      std::printf("%s", rs.back().RanksSummary().c_str());
    }
    std::fflush(stdout);
    i = next;
  }
  // One JSON array: the figures of each stage, in order (a chained stage's wall time is the chain's).
  if (coordinator && !a.stats_file.empty())
    WriteFileAtomically(a.stats_file, stats.tellp() > 0 ? stats.str() + "]\n" : std::string("[]\n"));
  if (!complete)
    throw std::runtime_error("some frames failed or were not computed (listed above); run the same command again to "
                             "compute just those");
}

void AddBatchCommand(CLI::App& app) {
  auto a = std::make_shared<BatchArgs>();
  auto* batch = app.add_subcommand(
      "batch", "Run per-frame stages over sessions, spread over MPI ranks when launched by mpirun/srun");
  batch->add_option("sessions", a->sessions, "Session folders (on storage every rank can read)")->required();
  batch->add_option("--stages", a->stages, "Stages, in order: " + StageNames())->delimiter(',')->capture_default_str();
  distributed::AddRunFlags(batch, &a->run);
  batch->add_option("--stats", a->stats_file, "Write the per-rank figures of each stage (a JSON array) to this file");
  batch->add_flag("--quiet", a->quiet, "Only the summaries");
  batch->add_flag("--no-chain", a->no_chain,
                  "Run each stage over all frames before the next (by default consecutive key, carve and track "
                  "take each frame through them in memory, in one process)");
  // Each stage's own options: "--<stage>-<option>", and "--<option>" where no other stage has it.
  std::set<std::string> reserved;
  for (const CLI::Option* o : batch->get_options())
    for (const std::string& n : o->get_lnames()) reserved.insert("--" + n);
  const std::set<std::string> shared = SharedOptionNames(reserved);
  for (const StageRegistration& r : StageRegistry()) {
    std::shared_ptr<StageCommand> cli = r.make();
    StageOptions options(batch, r.name, true, shared);
    cli->AddOptions(options);
    a->stage_cli[r.name] = cli;
  }
  batch->callback([a] { RunBatch(*a); });
}
}  // namespace

HULLCAP_COMMAND(batch, AddBatchCommand);

}  // namespace hullcap::app
