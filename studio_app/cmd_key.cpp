// hullcap key <session>: chroma-key silhouettes for every camera and frame of a session
// (docs/keying.md), with overlay previews, keying.json, and --evaluate against true silhouettes.
// The frames run through the frame runner (docs/distributed.md): under mpirun/srun they are spread
// over the ranks, and a stopped run is finished by running the same command again.
#include "studio_app/commands.h"

#include "capture/keying/key_frame.h"
#include "capture/keying/key_session.h"
#include "common/atomic_file.h"
#include "common/input_error.h"
#include "session/session.h"
#include "studio_app/distributed/frame_runner.h"
#include "studio_app/distributed/key_stage.h"
#include "studio_app/distributed/run_options_cli.h"

#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <mutex>
#include <stdexcept>

namespace hullcap::app {

namespace {
struct KeyArgs {
  std::string session;
  std::string options_file;
  bool no_auto_tune = false;
  bool no_previews = false;
  bool quiet = false;
  double threshold = 0;
  keying::KeySessionOptions opts;
  distributed::RunFlags run;
};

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
  auto a = std::make_shared<KeyArgs>();
  auto* key = app.add_subcommand("key", "Chroma-key silhouettes of a session (writes <session>/silhouettes/)");
  key->add_option("session", a->session, "Session folder")->required();
  key->add_option("--options", a->options_file, "Keyer options JSON (see key_options.json of an earlier run)");
  key->add_option("--threshold", a->threshold, "Clean-plate threshold in sigmas (turns auto-tuning of it off)");
  key->add_flag("--no-auto-tune", a->no_auto_tune, "Use the options as given, without tuning per camera");
  key->add_option("--preview-every", a->opts.preview_every, "Write an overlay preview every N frames");
  key->add_option("--preview-count", a->opts.preview_count, "Previews per camera when --preview-every is not given")
      ->capture_default_str();
  key->add_flag("--no-previews", a->no_previews, "Write no previews");
  key->add_option("--cameras", a->opts.cameras, "Only these cameras (names)")->delimiter(',');
  key->add_option("--first", a->opts.first_frame, "First frame (default: the session's first)");
  key->add_option("--count", a->opts.frame_count, "Number of frames (default: to the end)");
  key->add_flag("--evaluate", a->opts.evaluate,
                "Compare with <session>/ground_truth/silhouettes and print IoU, precision and recall per camera");
  key->add_flag("--quiet", a->quiet, "No progress bar and no per-frame warnings");
  distributed::AddRunFlags(key, &a->run);
  key->callback([a, key] {
    keying::KeySessionOptions o = a->opts;
    if (!a->options_file.empty())
      o.keyer = keying::KeyerOptions::FromJson(ReadFile(a->options_file), a->options_file);
    if (a->threshold > 0) {
      o.keyer.stat.threshold = a->threshold;
      o.keyer.stat.near_threshold = std::max(o.keyer.stat.near_threshold, a->threshold);
      o.auto_tune = false;
    }
    if (a->no_auto_tune) o.auto_tune = false;
    if (a->no_previews) o.preview_count = 0, o.preview_every = 0;
    const std::string err = o.Check();
    if (!err.empty()) throw InputError(err);
    distributed::RunOptions ro = distributed::ApplyRunFlags(a->run);
    if (key->get_option("--progress")->count() == 0) ro.progress_seconds = 0;  // the bar shows it
    const bool coordinator = distributed::IsCoordinatorProcess(ro.mpi);
    const double t0 = std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
    auto session = std::make_shared<const Session>(Session::Open(a->session));
    if (coordinator) {
      std::printf("key: %s, %d cameras, frames %d..%d%s\n", a->session.c_str(), session->rig().CameraCount(),
                  session->first_frame(), session->end_frame() - 1, o.auto_tune ? ", auto-tuning per camera" : "");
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
      if (a->quiet && warnings > 20) return;
      if (bar_shown) std::fprintf(stderr, "\n");
      bar_shown = false;
      std::fprintf(stderr, "warning: %s\n", w.c_str());
    };
    const distributed::KeyStage stage = distributed::MakeKeyStage(session, o, warn, ro);
    if (coordinator)
      for (const std::string& w : stage.plan->warnings) warn(w);
    const int cams = int(stage.plan->cameras.size());
    ro.on_progress = [&](int done_frames, int total_frames) {
      if (a->quiet || done_frames == 0) return;  // drawn after the first frame, as before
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
    const distributed::RunSummary run = distributed::RunFrames(stage.task, stage.frames, ro);
    if (!run.coordinator) return;
    keying::KeySessionResult r = *stage.result;
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count() - t0;
    for (const auto& c : r.report.cameras)
      std::printf("  %-8s %-11s %2d plates  %3d flagged  %s\n", c.camera.c_str(), c.mode.c_str(), c.clean_plate_frames,
                  c.FlaggedFrames(), c.tuning.c_str());
    if (r.evaluated) PrintEvaluation(r);
    std::printf("%s\n", r.Summary().c_str());
    std::printf("wrote %s/silhouettes/ (keying.json, key_options.json%s)\n", a->session.c_str(),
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
