// hullcap track <session> --template T: fit the body template to every frame's hull with the
// hierarchical rotation-only ICP; poses and fit status go to <session>/tracking/ (docs/icp.md).
#include "studio_app/commands.h"

#include "icp/track_session.h"
#include "icp/tracking_accuracy.h"
#include "rigs/input_error.h"
#include "skeleton/template_io.h"
#include "studio_app/app_progress.h"

#include <filesystem>
#include <iostream>

namespace hullcap::app {

namespace {

struct TrackArgs {
  std::string session;
  std::string template_path;
  TrackOptions options;
  bool no_recover = false;
  bool quiet = false;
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
  cmd->add_flag("--no-recover", a->no_recover, "Do not retry a poor frame from every root orientation");
  cmd->add_flag("--quiet", a->quiet, "No progress bar");
  cmd->callback([a] {
    if (!std::filesystem::is_directory(a->session))
      throw InputError("track: the session folder " + a->session + " does not exist.");
    if (!std::filesystem::is_regular_file(a->template_path))
      throw InputError("track: the template file " + a->template_path + " does not exist.");
    a->options.fit.recover = !a->no_recover;
    ProgressBar bar("track", !a->quiet);
    const TrackSessionResult r =
        TrackSession(a->session, a->template_path, a->options, [&bar](int done, int total) { bar.Update(done, total); });
    bar.Finish();
    std::cout << r.Summary() << "\n";
    const std::string truth = (std::filesystem::path(a->session) / "ground_truth" / "joints.csv").string();
    if (std::filesystem::exists(truth)) {
      const BodyTemplate body = LoadTemplate(a->template_path);
      const TrackingAccuracy acc = CompareWithTruth(body.model, r.frames, LoadTruthJoints(truth));
      std::cout << "against the simulator's ground truth:\n" << acc.Table() << "\n";
    }
    if (r.failed == int(r.frames.size())) throw InputError("track: no frame could be tracked.");
  });
}

}  // namespace

HULLCAP_COMMAND(track, AddTrackCommand);

}  // namespace hullcap::app
