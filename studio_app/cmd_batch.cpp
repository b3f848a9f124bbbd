// hullcap batch SESSION...: runs per-frame stages over several sessions with the frame runner
// (docs/distributed.md). Under `mpirun` / `srun` the frames of all sessions are pooled and spread over
// the ranks; alone it runs them in this process. Frames already done (valid for the current inputs
// and options) are skipped, so a stopped batch is finished by running the same command again.
#include "studio_app/commands.h"

#include "common/atomic_file.h"
#include "common/input_error.h"
#include "session/session.h"
#include "studio_app/distributed/frame_runner.h"
#include "studio_app/distributed/run_options_cli.h"
#include "studio_app/distributed/stage_task.h"
#include "studio_app/stage_registry.h"

#include <cstdio>
#include <functional>
#include <iostream>
#include <map>
#include <memory>
#include <set>
#include <sstream>

namespace hullcap::app {

namespace {

struct BatchArgs {
  std::vector<std::string> sessions;
  std::vector<std::string> stages{"digest"};
  std::string stats_file;
  bool quiet = false;
  distributed::RunFlags run;
  // Every registered stage's options (stage_registry.h), by stage name.
  std::map<std::string, std::shared_ptr<StageCommand>> stage_cli;
};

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

  std::ostringstream stats;
  bool complete = true;
  // Stage after stage (a stage reads what the one before wrote); the frames of all sessions in one run.
  for (const std::string& stage : a.stages) {
    std::vector<distributed::TaskFrames> tasks;
    for (const auto& s : sessions)
      tasks.push_back(distributed::StageTaskFrames(a.stage_cli.at(stage)->Make(s, ro, nullptr)));
    if (coordinator && !a.quiet) {
      std::printf("batch: %s over %zu session%s\n", stage.c_str(), sessions.size(), sessions.size() == 1 ? "" : "s");
      std::fflush(stdout);
    }
    const distributed::RunSummary r = distributed::RunFrameTasks(tasks, ro);
    complete = complete && r.complete();
    if (!r.coordinator) continue;
    for (std::size_t i = 0; i < r.tasks.size(); ++i)
      std::printf("  %s: %s", sessions[i]->dir().c_str(), r.tasks[i].Summary().c_str());
    std::printf("%s", r.RanksSummary().c_str());
    std::fflush(stdout);
    stats << (stats.tellp() > 0 ? "," : "[") << r.StatsJson();
  }
  // One JSON array: the figures of each stage, in order.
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
