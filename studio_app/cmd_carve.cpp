// hullcap carve <session>: the visual hull of every frame from the session's silhouettes. The frames
// run through the frame runner (docs/distributed.md): under mpirun/srun they are spread over the
// ranks, and a stopped run is finished by running the same command again.
#include "studio_app/commands.h"
#include "studio_app/app_progress.h"

#include "carve/session_carver.h"
#include "session/session.h"
#include "studio_app/distributed/carve_stage.h"
#include "studio_app/distributed/frame_runner.h"
#include "studio_app/distributed/run_options_cli.h"

#include <chrono>
#include <stdexcept>

#include <cstdio>
#include <iostream>

namespace hullcap::app {

namespace {

void AddCarveCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("carve", "Carve per-frame visual hulls from a session's silhouettes into <session>/hulls");
  auto session = std::make_shared<std::string>();
  auto opt = std::make_shared<SessionCarveOptions>();
  auto carver = std::make_shared<std::string>("octree");
  auto no_mesh = std::make_shared<bool>(false);
  auto run_flags = std::make_shared<distributed::RunFlags>();
  cmd->add_option("session", *session, "Session folder (with silhouettes/ from 'hullcap key')")->required();
  cmd->add_option("--voxel", opt->carve.voxel_size, "Voxel edge in metres (0.005 for scans)")->capture_default_str();
  cmd->add_option("--tolerate", opt->carve.max_rejections,
                  "Keep voxels rejected by at most this many cameras (1 survives one bad silhouette)")
      ->capture_default_str();
  cmd->add_option("--min-views", opt->carve.min_views, "Cameras that must see a voxel")->capture_default_str();
  cmd->add_option("--threshold", opt->carve.accept_threshold,
                  "Silhouette value (bilinear, 0..1) at which a camera accepts a voxel centre")
      ->capture_default_str();
  cmd->add_option("--dilate", opt->carve.dilate_pixels, "Dilate silhouettes by this many pixels first")->capture_default_str();
  cmd->add_option("--carver", *carver, "octree or dense (the slow reference)")->capture_default_str();
  cmd->add_option("--first", opt->first_frame, "First frame (-1 = the session's first)")->capture_default_str();
  cmd->add_option("--count", opt->frame_count, "Number of frames (-1 = all)")->capture_default_str();
  cmd->add_option("--out", opt->out_dir, "Output folder (default <session>/hulls)");
  cmd->add_flag("--obj", opt->write_obj, "Also write each mesh as <frame>.obj");
  cmd->add_flag("--no-mesh", *no_mesh, "Write no meshes (occupancy and surface points only)");
  distributed::AddRunFlags(cmd, run_flags.get());
  cmd->callback([cmd, session, opt, carver, no_mesh, run_flags] {
    opt->carve.carver = ParseCarverKind(*carver);
    if (*no_mesh) {
      opt->carve.mesh = false;
      opt->write_ply = opt->write_obj = false;
    }
    distributed::RunOptions ro = distributed::ApplyRunFlags(*run_flags);
    if (cmd->get_option("--progress")->count() == 0) ro.progress_seconds = 0;  // the bar shows it
    const bool coordinator = distributed::IsCoordinatorProcess(ro.mpi);
    const auto t0 = std::chrono::steady_clock::now();
    if (coordinator)
      std::cout << "carve: " << *session << " (" << ToString(opt->carve.carver) << ", " << opt->carve.voxel_size * 100
                << " cm voxels, tolerate " << opt->carve.max_rejections << ")" << std::endl;
    auto opened = std::make_shared<const Session>(Session::Open(*session));
    if (coordinator)
      for (const std::string& n : opened->notes()) std::cout << "  note: " << n << std::endl;
    const distributed::CarveStage stage = distributed::MakeCarveStage(opened, *opt);
    ProgressBar bar("carve", coordinator);
    ro.on_progress = [&bar](int done, int total) {
      if (done > 0) bar.Update(done, total);  // drawn after the first frame, as before
    };
    const distributed::RunSummary run = distributed::RunFrames(stage.task, stage.frames, ro);
    bar.Finish();
    if (!run.coordinator) return;
    SessionCarveResult r = *stage.result;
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
