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
#include "studio_app/distributed/session_digest_stage.h"
#include "studio_app/distributed/key_stage.h"
#include "studio_app/distributed/carve_stage.h"
#include "studio_app/distributed/track_stage.h"

#include <cstdio>
#include <functional>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>

namespace hullcap::app {

namespace {
using distributed::FrameOutcome;
using distributed::FrameRecord;
using distributed::FrameStatus;
using distributed::FrameTask;

struct BatchArgs {
  std::vector<std::string> sessions;
  std::vector<std::string> stages{"digest"};
  std::string stats_file;
  bool quiet = false;
  distributed::RunFlags run;
  keying::KeySessionOptions key;
  bool key_no_auto_tune = false;
  SessionCarveOptions carve;
  std::string template_path;
  TrackOptions track;
};

// A stage the batch can run: builds the stage's frame task for one session. Stages whose commands
// expose a per-frame function are added here (docs/distributed.md, "Adding a stage").
using StageFactory = std::function<distributed::TaskFrames(std::shared_ptr<const Session>, const BatchArgs&)>;

const std::map<std::string, StageFactory>& Stages() {
  static const std::map<std::string, StageFactory> stages{
      {"digest",
       [](std::shared_ptr<const Session> s, const BatchArgs&) {
         const std::vector<int> frames = distributed::SessionFrames(*s);
         return distributed::TaskFrames{distributed::MakeDigestTask(std::move(s)), frames};
       }},
      {"key",
       [](std::shared_ptr<const Session> s, const BatchArgs& a) {
         keying::KeySessionOptions o = a.key;
         if (a.key_no_auto_tune) o.auto_tune = false;
         distributed::KeyStage k = distributed::MakeKeyStage(std::move(s), o, nullptr, distributed::ApplyRunFlags(a.run));
         return distributed::TaskFrames{k.task, k.frames};
       }},
      {"carve",
       [](std::shared_ptr<const Session> s, const BatchArgs& a) {
         distributed::CarveStage c = distributed::MakeCarveStage(std::move(s), a.carve);
         return distributed::TaskFrames{c.task, c.frames};
       }},
      {"track",
       [](std::shared_ptr<const Session> s, const BatchArgs& a) {
         if (a.template_path.empty())
           throw InputError("--stages track needs --template (the body template from 'hullcap scan')");
         distributed::TrackStage t = distributed::MakeTrackStage(std::move(s), a.template_path, a.track);
         return distributed::TaskFrames{t.task, t.frames};
       }},
  };
  return stages;
}

std::string StageList() {
  std::string names;
  for (const auto& [name, factory] : Stages()) names += (names.empty() ? "" : ", ") + name;
  return names;
}

void RunBatch(const BatchArgs& a) {
  distributed::RunOptions ro = distributed::ApplyRunFlags(a.run);
  if (a.quiet) ro.progress_seconds = 0;
  const bool coordinator = distributed::IsCoordinatorProcess(ro.mpi);
  if (a.stages.empty()) throw InputError("--stages: name at least one stage (" + StageList() + ")");
  for (const std::string& stage : a.stages)
    if (!Stages().count(stage))
      throw InputError("--stages: unknown stage '" + stage + "' (the batch runs: " + StageList() + ")");

  std::vector<std::shared_ptr<const Session>> sessions;
  for (const std::string& dir : a.sessions) sessions.push_back(std::make_shared<const Session>(Session::Open(dir)));

  std::ostringstream stats;
  bool complete = true;
  // Stage after stage (a stage reads what the one before wrote); the frames of all sessions in one run.
  for (const std::string& stage : a.stages) {
    std::vector<distributed::TaskFrames> tasks;
    for (const auto& s : sessions) tasks.push_back(Stages().at(stage)(s, a));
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
  batch->add_option("--stages", a->stages, "Stages, in order: " + StageList())->delimiter(',')->capture_default_str();
  distributed::AddRunFlags(batch, &a->run);
  batch->add_flag("--no-auto-tune", a->key_no_auto_tune, "key: use the keyer options as given, without tuning per camera");
  batch->add_option("--preview-count", a->key.preview_count, "key: overlay previews per camera")->capture_default_str();
  batch->add_option("--voxel", a->carve.carve.voxel_size, "carve: voxel edge in metres")->capture_default_str();
  batch->add_option("--tolerate", a->carve.carve.max_rejections, "carve: keep voxels rejected by at most this many cameras")
      ->capture_default_str();
  batch->add_option("--template", a->template_path, "track: body template file (from 'hullcap scan')");
  batch->add_option("--stats", a->stats_file, "Write the per-rank figures of each stage (a JSON array) to this file");
  batch->add_flag("--quiet", a->quiet, "Only the summaries");
  batch->callback([a] { RunBatch(*a); });
}
}  // namespace

HULLCAP_COMMAND(batch, AddBatchCommand);

}  // namespace hullcap::app
