// The track stage on the command line: its options, for `hullcap track` and `hullcap batch`.
#include "studio_app/stage_registry.h"

#include "common/input_error.h"
#include "icp/track_stage.h"
#include "session/session.h"

#include <filesystem>

namespace hullcap::app {
namespace {

class TrackStageCommand final : public StageCommand {
 public:
  void AddOptions(StageOptions& o) override {
    TrackOptions& t = options_;
    o.Option("--template", template_path_, "Body template file (from 'hullcap scan')", false);
    o.Option("--first", t.first_frame, "First frame (-1 = the session's first)");
    o.Option("--count", t.frame_count, "Number of frames (-1 = all)");
    o.SessionPath("--hulls", t.hull_dir, "Folder of the hulls (default <session>/hulls)");
    o.SessionPath("--out", t.out_dir, "Output folder (default <session>/tracking)");
    if (!o.batch()) {
      o.Flag("--from-previous", t.from_previous,
             "Start each frame from the previous frame's pose (frames then run one after another)");
      o.Flag("--start-pose-first", start_pose_first_,
             "With --from-previous, try the previous pose's root alone first and rank the other root starts only "
             "when that fit is not confident (faster; the live studio's default; docs/icp.md)");
    }
    o.Option("--refine", t.fit.refine.iterations,
             "Iterations of the articulated refinement after the hierarchy (0 = the paper's hierarchy alone)");
    o.Option("--hypotheses", t.fit.root_hypotheses, "Root placements carried through the hierarchy");
    o.Option("--yaw-candidates", t.fit.root_yaw_candidates, "Root starting orientations about the vertical");
    o.Option("--data-spacing", t.fit.data_spacing, "Spacing the hull's points are thinned to, metres");
    o.Flag("--no-recover", no_recover_,
           "Do not retry a poor frame (its poorly matched limbs, then the root from every orientation)");
  }

  std::shared_ptr<FrameStage> Make(std::shared_ptr<const Session> session, const distributed::RunOptions&,
                                   const StageWarning&) override {
    if (template_path_.empty())
      throw InputError("the track stage needs --template (the body template from 'hullcap scan')");
    if (!std::filesystem::is_regular_file(template_path_))
      throw InputError("track: the template file " + template_path_ + " does not exist.");
    return std::make_shared<TrackStage>(std::move(session), template_path_, Options());
  }

  TrackOptions Options() const {
    TrackOptions t = options_;
    t.fit.recover = !no_recover_;
    t.fit.start_pose_first = start_pose_first_;
    return t;
  }

 private:
  TrackOptions options_;
  std::string template_path_;
  bool no_recover_ = false;
  bool start_pose_first_ = false;
};

}  // namespace

HULLCAP_STAGE(track, "the body template fitted to every hull (<session>/tracking)", TrackStageCommand);

}  // namespace hullcap::app
