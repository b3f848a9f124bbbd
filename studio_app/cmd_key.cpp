// hullcap key <session>: chroma-key silhouettes for every camera and frame of a session
// (docs/keying.md), with overlay previews, keying.json, and --evaluate against true silhouettes.
// The frames run through the frame runner (docs/distributed.md): under mpirun/srun they are spread
// over the ranks, and a stopped run is finished by running the same command again.
#include "studio_app/commands.h"

#include "capture/keying/key_stage.h"
#include "common/input_error.h"
#include "session/session.h"
#include "studio_app/distributed/frame_runner.h"
#include "studio_app/distributed/run_options_cli.h"
#include "studio_app/distributed/stage_task.h"
#include "studio_app/stage_registry.h"

#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <mutex>
#include <stdexcept>

namespace hullcap::app {

namespace {
void PrintEvaluation(const keying::KeySessionResult& r) {
  std::printf("\n%-10s %7s %9s %9s %9s %9s %9s\n", "camera", "frames", "IoU", "min IoU", "precision", "recall", "mode");
  for (const auto& c : r.report.cameras) {
    if (!c.has_evaluation) continue;
    const auto& e = c.evaluation;
    std::printf("%-10s %7d %9.4f %9.4f %9.4f %9.4f %9s\n", c.camera.c_str(), e.frames, e.total.iou(), e.min_frame_iou,
                e.total.precision(), e.total.recall(), c.mode.c_str());
  }
  double mean = 0, worst = 1;
  int n = 0;
  for (const auto& c : r.report.cameras)
    if (c.has_evaluation) mean += c.evaluation.total.iou(), worst = std::min(worst, c.evaluation.total.iou()), ++n;
  if (n)
    std::printf("%-10s %7d %9.4f %9.4f %9.4f %9.4f   (camera mean IoU %.4f, worst camera %.4f)\n", "all",
                r.evaluation_total.frames, r.evaluation_total.total.iou(), r.evaluation_total.min_frame_iou,
                r.evaluation_total.total.precision(), r.evaluation_total.total.recall(), mean / n, worst);
}

void AddKeyCommand(CLI::App& app) {
  auto session_dir = std::make_shared<std::string>();
  auto quiet = std::make_shared<bool>(false);
  auto run_flags = std::make_shared<distributed::RunFlags>();
  std::shared_ptr<StageCommand> stage_cli = FindStage("key").make();
  auto* key = app.add_subcommand("key", "Chroma-key silhouettes of a session (writes <session>/silhouettes/)");
  key->add_option("session", *session_dir, "Session folder")->required();
  StageOptions options(key, "key", false);
  stage_cli->AddOptions(options);
  key->add_flag("--quiet", *quiet, "No progress bar and no per-frame warnings");
  distributed::AddRunFlags(key, run_flags.get());
  key->callback([session_dir, quiet, run_flags, stage_cli, key] {
    distributed::RunOptions ro = distributed::ApplyRunFlags(*run_flags);
    if (key->get_option("--progress")->count() == 0) ro.progress_seconds = 0;  // the bar shows it
    const bool coordinator = distributed::IsCoordinatorProcess(ro.mpi);
    const double t0 = std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
    auto session = std::make_shared<const Session>(Session::Open(*session_dir));
    const bool tuning = key->get_option("--no-auto-tune")->count() == 0 && key->get_option("--threshold")->count() == 0;
    if (coordinator) {
      std::printf("key: %s, %d cameras, frames %d..%d%s\n", session_dir->c_str(), session->rig().CameraCount(),
                  session->first_frame(), session->end_frame() - 1, tuning ? ", auto-tuning per camera" : "");
      for (const std::string& n : session->notes()) std::printf("  note: %s\n", n.c_str());
      std::fflush(stdout);
    }

    int warnings = 0;
    auto last = std::chrono::steady_clock::now() - std::chrono::seconds(1);
    bool bar_shown = false;
    std::mutex mu;
    const auto warn = [&](const std::string& w) {
      std::lock_guard<std::mutex> lock(mu);
      ++warnings;
      if (*quiet && warnings > 20) return;
      if (bar_shown) std::fprintf(stderr, "\n");
      bar_shown = false;
      std::fprintf(stderr, "warning: %s\n", w.c_str());
    };
    const auto stage = std::dynamic_pointer_cast<keying::KeyStage>(stage_cli->Make(session, ro, warn));
    if (coordinator)
      for (const std::string& w : stage->plan().warnings) warn(w);
    const int cams = int(stage->plan().cameras.size());
    ro.on_progress = [&](int done_frames, int total_frames) {
      if (*quiet || done_frames == 0) return;  // drawn after the first frame, as before
      std::lock_guard<std::mutex> lock(mu);
      const int done = done_frames * cams, total = total_frames * cams;
      const auto now = std::chrono::steady_clock::now();
      if (done != total && now - last < std::chrono::milliseconds(200)) return;
      last = now;
      const int width = 40, fill = total ? width * done / total : width;
      std::fprintf(stderr, "\r  [%s%s] %d/%d camera-frames", std::string(fill, '#').c_str(),
                   std::string(width - fill, '.').c_str(), done, total);
      bar_shown = true;
      if (done == total) std::fprintf(stderr, "\n"), bar_shown = false;
    };
    const distributed::RunSummary run = distributed::RunFrames(distributed::StageTask(stage), stage->frames(), ro);
    if (!run.coordinator) return;
    keying::KeySessionResult r = stage->result();
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count() - t0;
    for (const auto& c : r.report.cameras)
      std::printf("  %-8s %-11s %2d plates  %3d flagged  %s\n", c.camera.c_str(), c.mode.c_str(), c.clean_plate_frames,
                  c.FlaggedFrames(), c.tuning.c_str());
    if (r.evaluated) PrintEvaluation(r);
    std::printf("%s\n", r.Summary().c_str());
    std::printf("wrote %s/silhouettes/ (keying.json, key_options.json%s)\n", session_dir->c_str(),
                r.previews_written ? ", preview/" : "");
    // What the runner adds: ranks, frames valid from an earlier run, frames that failed.
    if (run.used_mpi || !run.complete() || run.tasks.at(0).reused > 0) std::printf("%s", run.Summary().c_str());
    if (!run.complete())
      throw std::runtime_error("some frames were not keyed (listed above); run the same command again to key just those");
  });
}
}  // namespace

HULLCAP_COMMAND(key, AddKeyCommand);

}  // namespace hullcap::app
