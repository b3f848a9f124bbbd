// hullcap track <session> --template T: fit the body template to every frame's hull with the
// hierarchical rotation-only ICP; poses and fit status go to <session>/tracking/ (docs/icp.md).
// The frames run through the frame runner (docs/distributed.md): under mpirun/srun they are spread
// over the ranks, and a stopped run is finished by running the same command again. --from-previous
// chains the frames, so it runs in one process as before.
#include "studio_app/commands.h"

#include "common/input_error.h"
#include "icp/track_session.h"
#include "icp/track_stage.h"
#include "icp/tracking_accuracy.h"
#include "session/session.h"
#include "session/session_layout.h"
#include "studio_app/app_progress.h"
#include "studio_app/distributed/frame_runner.h"
#include "studio_app/distributed/run_options_cli.h"
#include "studio_app/distributed/stage_task.h"
#include "studio_app/stage_registry.h"

#include <filesystem>
#include <iostream>
#include <stdexcept>

namespace hullcap::app {

namespace {

void AddTrackCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("track", "Fit the body template to every frame's hull (hierarchical ICP)");
  auto session = std::make_shared<std::string>();
  auto quiet = std::make_shared<bool>(false);
  auto run_flags = std::make_shared<distributed::RunFlags>();
  std::shared_ptr<StageCommand> stage_cli = FindStage("track").make();
  cmd->add_option("session", *session, "Performance session folder (with hulls/ from 'hullcap carve')")->required();
  StageOptions options(cmd, "track", false);
  stage_cli->AddOptions(options);
  cmd->get_option("--template")->required();
  cmd->add_flag("--quiet", *quiet, "No progress bar");
  distributed::AddRunFlags(cmd, run_flags.get());
  cmd->callback([cmd, session, quiet, run_flags, stage_cli] {
    if (!std::filesystem::is_directory(*session))
      throw InputError("track: the session folder " + *session + " does not exist.");
    distributed::RunOptions ro = distributed::ApplyRunFlags(*run_flags);
    if (cmd->get_option("--progress")->count() == 0) ro.progress_seconds = 0;  // the bar shows it
    const auto stage = std::dynamic_pointer_cast<TrackStage>(
        stage_cli->Make(std::make_shared<const Session>(Session::Open(*session)), ro, nullptr));
    const distributed::LaunchInfo launch = distributed::DetectLaunch();
    const bool spread = ro.mpi == distributed::MpiMode::kOn || (ro.mpi == distributed::MpiMode::kAuto && launch.under_mpi);
    const bool from_previous = stage->options().from_previous;
    if (from_previous && spread && launch.size != 1)
      throw InputError("track: --from-previous starts each frame from the previous frame's pose, so the frames cannot be "
                       "spread over " + (launch.size > 1 ? std::to_string(launch.size) + " " : std::string("several ")) +
                       "ranks; run it as one process (without mpirun) or leave --from-previous out.");
    TrackSessionResult r;
    distributed::RunSummary run;
    if (from_previous) {  // frames chained: one process, in order, no resume
      ProgressBar bar("track", !*quiet);
      r = stage->TrackAll([&bar](int done, int total) { bar.Update(done, total); });
      bar.Finish();
    } else {
      ProgressBar bar("track", !*quiet && distributed::IsCoordinatorProcess(ro.mpi));
      ro.on_progress = [&bar](int done, int total) { bar.Update(done, total); };
      run = distributed::RunFrames(distributed::StageTask(stage), stage->frames(), ro);
      bar.Finish();
      if (!run.coordinator) return;
      r = stage->result();
    }
    std::cout << r.Summary() << "\n";
    const std::string truth = SessionLayout(*session).TruthJoints();
    if (std::filesystem::exists(truth)) {
      const TrackingAccuracy acc = CompareWithTruth(stage->body().model, r.frames, LoadTruthJoints(truth));
      std::cout << "against the simulator's ground truth:\n" << acc.Table() << "\n";
    }
    // What the runner adds: ranks, frames valid from an earlier run, frames that failed.
    if (!run.tasks.empty() && (run.used_mpi || !run.complete() || run.tasks.at(0).reused > 0)) std::cout << run.Summary();
    if (r.failed == int(r.frames.size())) throw InputError("track: no frame could be tracked.");
    if (!run.complete())
      throw std::runtime_error("some frames were not tracked (listed above); run the same command again to track just those");
  });
}

}  // namespace

HULLCAP_COMMAND(track, AddTrackCommand);

}  // namespace hullcap::app
