// hullcap track <session> --template T: fit the body template to every frame's hull with the
// hierarchical rotation-only ICP; poses and fit status go to <session>/tracking/ (docs/icp.md).
// The frames run through the frame runner (docs/distributed.md): under mpirun/srun they are spread
// over the ranks, and a stopped run is finished by running the same command again. --from-previous
// chains the frames, so it runs in one process as before.
#include "studio_app/commands.h"

#include "icp/track_session.h"
#include "icp/tracking_accuracy.h"
#include "common/input_error.h"
#include "session/session.h"
#include "skeleton/template_io.h"
#include "studio_app/app_progress.h"
#include "studio_app/distributed/frame_runner.h"
#include "studio_app/distributed/run_options_cli.h"
#include "studio_app/distributed/track_stage.h"

#include <filesystem>
#include <iostream>
#include <stdexcept>

namespace hullcap::app {

namespace {

struct TrackArgs {
  std::string session;
  std::string template_path;
  TrackOptions options;
  bool no_recover = false;
  bool quiet = false;
  distributed::RunFlags run;
};

void AddTrackCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("track", "Fit the body template to every frame's hull (hierarchical ICP)");
  auto a = std::make_shared<TrackArgs>();
  TrackOptions& o = a->options;
  cmd->add_option("session", a->session, "Performance session folder (with hulls/ from 'hullcap carve')")->required();
  cmd->add_option("--template", a->template_path, "Body template file (from 'hullcap scan')")->required();
  cmd->add_option("--first", o.first_frame, "First frame (-1 = the session's first)")->capture_default_str();
  cmd->add_option("--count", o.frame_count, "Number of frames (-1 = all)")->capture_default_str();
  cmd->add_option("--hulls", o.hull_dir, "Folder of the hulls (default <session>/hulls)");
  cmd->add_option("--out", o.out_dir, "Output folder (default <session>/tracking)");
  cmd->add_flag("--from-previous", o.from_previous,
                "Start each frame from the previous frame's pose (frames then run one after another)");
  cmd->add_option("--refine", o.fit.refine.iterations,
                  "Iterations of the articulated refinement after the hierarchy (0 = the paper's hierarchy alone)")
      ->capture_default_str();
  cmd->add_option("--hypotheses", o.fit.root_hypotheses, "Root placements carried through the hierarchy")
      ->capture_default_str();
  cmd->add_option("--yaw-candidates", o.fit.root_yaw_candidates, "Root starting orientations about the vertical")
      ->capture_default_str();
  cmd->add_option("--data-spacing", o.fit.data_spacing, "Spacing the hull's points are thinned to, metres")
      ->capture_default_str();
  cmd->add_flag("--no-recover", a->no_recover, "Do not retry a poor frame (its poorly matched limbs, then the root from every orientation)");
  cmd->add_flag("--quiet", a->quiet, "No progress bar");
  distributed::AddRunFlags(cmd, &a->run);
  cmd->callback([a, cmd] {
    if (!std::filesystem::is_directory(a->session))
      throw InputError("track: the session folder " + a->session + " does not exist.");
    if (!std::filesystem::is_regular_file(a->template_path))
      throw InputError("track: the template file " + a->template_path + " does not exist.");
    a->options.fit.recover = !a->no_recover;
    distributed::RunOptions ro = distributed::ApplyRunFlags(a->run);
    if (cmd->get_option("--progress")->count() == 0) ro.progress_seconds = 0;  // the bar shows it
    const distributed::LaunchInfo launch = distributed::DetectLaunch();
    const bool spread = ro.mpi == distributed::MpiMode::kOn || (ro.mpi == distributed::MpiMode::kAuto && launch.under_mpi);
    if (a->options.from_previous && spread && launch.size != 1)
      throw InputError("track: --from-previous starts each frame from the previous frame's pose, so the frames cannot be "
                       "spread over " + (launch.size > 1 ? std::to_string(launch.size) + " " : std::string("several ")) +
                       "ranks; run it as one process (without mpirun) or leave --from-previous out.");
    TrackSessionResult r;
    distributed::RunSummary run;
    if (a->options.from_previous) {  // frames chained: one process, in order, no resume
      ProgressBar bar("track", !a->quiet);
      r = TrackSession(a->session, a->template_path, a->options, [&bar](int done, int total) { bar.Update(done, total); });
      bar.Finish();
    } else {
      const distributed::TrackStage stage = distributed::MakeTrackStage(
          std::make_shared<const Session>(Session::Open(a->session)), a->template_path, a->options);
      ProgressBar bar("track", !a->quiet && distributed::IsCoordinatorProcess(ro.mpi));
      ro.on_progress = [&bar](int done, int total) { bar.Update(done, total); };
      run = distributed::RunFrames(stage.task, stage.frames, ro);
      bar.Finish();
      if (!run.coordinator) return;
      r = *stage.result;
    }
    std::cout << r.Summary() << "\n";
    const std::string truth = (std::filesystem::path(a->session) / "ground_truth" / "joints.csv").string();
    if (std::filesystem::exists(truth)) {
      const BodyTemplate body = LoadTemplate(a->template_path);
      const TrackingAccuracy acc = CompareWithTruth(body.model, r.frames, LoadTruthJoints(truth));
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
