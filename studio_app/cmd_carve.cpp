// hullcap carve <session>: the visual hull of every frame from the session's silhouettes. The frames
// run through the frame runner (docs/distributed.md): under mpirun/srun they are spread over the
// ranks, and a stopped run is finished by running the same command again.
#include "studio_app/commands.h"
#include "studio_app/app_progress.h"

#include "carve/carve_stage.h"
#include "session/session.h"
#include "studio_app/distributed/frame_runner.h"
#include "studio_app/distributed/run_options_cli.h"
#include "studio_app/distributed/stage_task.h"
#include "studio_app/stage_registry.h"

#include <chrono>
#include <stdexcept>

#include <cstdio>
#include <iostream>

namespace hullcap::app {

namespace {

void AddCarveCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("carve", "Carve per-frame visual hulls from a session's silhouettes into <session>/hulls");
  auto session = std::make_shared<std::string>();
  std::shared_ptr<StageCommand> stage_cli = FindStage("carve").make();
  auto run_flags = std::make_shared<distributed::RunFlags>();
  cmd->add_option("session", *session, "Session folder (with silhouettes/ from 'hullcap key')")->required();
  StageOptions options(cmd, "carve", false);
  stage_cli->AddOptions(options);
  distributed::AddRunFlags(cmd, run_flags.get());
  cmd->callback([cmd, session, stage_cli, run_flags] {
    distributed::RunOptions ro = distributed::ApplyRunFlags(*run_flags);
    if (cmd->get_option("--progress")->count() == 0) ro.progress_seconds = 0;  // the bar shows it
    const bool coordinator = distributed::IsCoordinatorProcess(ro.mpi);
    const auto t0 = std::chrono::steady_clock::now();
    auto opened = std::make_shared<const Session>(Session::Open(*session));
    const auto stage = std::dynamic_pointer_cast<CarveStage>(stage_cli->Make(opened, ro, nullptr));
    const SessionCarveOptions& opt = stage->options();
    if (coordinator) {
      std::cout << "carve: " << *session << " (" << ToString(opt.carve.carver) << ", " << opt.carve.voxel_size * 100
                << " cm voxels, tolerate " << opt.carve.max_rejections << ")" << std::endl;
      for (const std::string& n : opened->notes()) std::cout << "  note: " << n << std::endl;
    }
    ProgressBar bar("carve", coordinator);
    ro.on_progress = [&bar](int done, int total) {
      if (done > 0) bar.Update(done, total);  // drawn after the first frame, as before
    };
    const distributed::RunSummary run = distributed::RunFrames(distributed::StageTask(stage), stage->frames(), ro);
    bar.Finish();
    if (!run.coordinator) return;
    SessionCarveResult r = stage->result();
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::cout << r.Summary() << "\n";
    int shown = 0;
    for (const FrameCarveRecord& rec : r.records) {
      if (!rec.flagged || shown >= 10) continue;
      ++shown;
      std::string why = rec.result.reason;
      for (const UnknownCamera& u : rec.unknown_cameras)
        why += (why.empty() ? "" : "; ") + u.camera + " silhouette " + u.why;
      std::cout << "  frame " << rec.frame << " flagged: " << why << "\n";
    }
    if (r.flagged > shown) std::cout << "  ... " << (r.flagged - shown) << " more flagged frames in " << r.out_dir << "/carve.json\n";
    std::cout << "wrote " << r.out_dir << "/carve.json and carve_options.json (" << r.seconds << " s)\n";
    // What the runner adds: ranks, frames valid from an earlier run, frames that failed.
    if (run.used_mpi || !run.complete() || run.tasks.at(0).reused > 0) std::cout << run.Summary();
    if (!run.complete())
      throw std::runtime_error("some frames were not carved (listed above); run the same command again to carve just those");
  });
}

}  // namespace

HULLCAP_COMMAND(carve, AddCarveCommand);

}  // namespace hullcap::app
