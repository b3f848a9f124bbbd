// The key stage on the command line: its options, for `hullcap key` and `hullcap batch`. Under MPI
// each camera's keyer model is built once for the whole job (by one rank) and shared.
#include "studio_app/stage_registry.h"

#include "capture/keying/camera_model_wire.h"
#include "capture/keying/key_stage.h"
#include "common/atomic_file.h"
#include "common/input_error.h"
#include "session/session.h"
#include "studio_app/distributed/shared_work.h"

#include <tbb/parallel_for.h>

#include <map>
#include <mutex>

namespace hullcap::app {
namespace {

// The plan's models built once for the whole job: each rank builds its share of the cameras and
// every rank decodes the others' (KeyerModel::Build from the shared statistics, milliseconds), so
// the models, and every output byte, are the ones a single process builds.
keying::CameraModelProvider SharedModels(std::shared_ptr<const Session> session,
                                         const keying::KeySessionOptions& options,
                                         const distributed::RunOptions& run) {
  return [session, options, run](const std::vector<int>& cameras) {
    std::map<int, keying::CameraModelBuild> built_here;
    std::mutex mu;
    const std::vector<std::string> bytes = distributed::BuildOnceAndShare(
        int(cameras.size()),
        [&](const std::vector<int>& items) {
          std::vector<std::string> out(items.size());
          tbb::parallel_for(std::size_t(0), items.size(), [&](std::size_t k) {
            const int camera = cameras[std::size_t(items[k])];
            keying::CleanPlateStats stats;
            keying::CameraModelBuild b = keying::BuildCameraModel(*session, camera, options, &stats);
            out[k] = keying::EncodeCameraModel(camera, b, stats);
            std::lock_guard<std::mutex> lock(mu);
            built_here[items[k]] = std::move(b);
          });
          return out;
        },
        run);
    std::vector<keying::CameraModelBuild> builds(cameras.size());
    tbb::parallel_for(std::size_t(0), cameras.size(), [&](std::size_t i) {
      const auto it = built_here.find(int(i));
      if (it != built_here.end()) {
        builds[i] = it->second;
        return;
      }
      const std::string& name = session->rig().cameras.at(std::size_t(cameras[i])).name;
      builds[i] = keying::DecodeCameraModel(*session, cameras[i], bytes[i], "the keyer model of camera " + name +
                                                                                " received from another rank");
    });
    return builds;
  };
}

class KeyStageCommand final : public StageCommand {
 public:
  void AddOptions(StageOptions& o) override {
    keying::KeySessionOptions& k = options_;
    o.Option("--options", options_file_, "Keyer options JSON (see key_options.json of an earlier run)", false);
    o.Option("--threshold", threshold_, "Clean-plate threshold in sigmas (turns auto-tuning of it off)", false);
    o.Flag("--no-auto-tune", no_auto_tune_, "Use the options as given, without tuning per camera");
    o.Option("--preview-every", k.preview_every, "Write an overlay preview every N frames", false);
    o.Option("--preview-count", k.preview_count, "Previews per camera when --preview-every is not given");
    o.Flag("--no-previews", no_previews_, "Write no previews");
    o.Option("--cameras", k.cameras, "Only these cameras (names)", false)->delimiter(',');
    o.Option("--first", k.first_frame, "First frame (default: the session's first)", false);
    o.Option("--count", k.frame_count, "Number of frames (default: to the end)", false);
    o.Flag("--evaluate", k.evaluate,
           "Compare with <session>/ground_truth/silhouettes and print IoU, precision and recall per camera");
  }

  std::shared_ptr<FrameStage> Make(std::shared_ptr<const Session> session, const distributed::RunOptions& run,
                                   const StageWarning& warning) override {
    const keying::KeySessionOptions o = Options();
    keying::CameraModelProvider models;
    if (distributed::UsesMpi(run)) models = SharedModels(session, o, run);
    return std::make_shared<keying::KeyStage>(std::move(session), o, models, warning);
  }

  // The options as parsed (the options file, the threshold and the flags applied); throws InputError.
  keying::KeySessionOptions Options() const {
    keying::KeySessionOptions o = options_;
    if (!options_file_.empty()) o.keyer = keying::KeyerOptions::FromJson(ReadFile(options_file_), options_file_);
    if (threshold_ > 0) {
      o.keyer.stat.threshold = threshold_;
      o.keyer.stat.near_threshold = std::max(o.keyer.stat.near_threshold, threshold_);
      o.auto_tune = false;
    }
    if (no_auto_tune_) o.auto_tune = false;
    if (no_previews_) o.preview_count = 0, o.preview_every = 0;
    if (const std::string err = o.Check(); !err.empty()) throw InputError(err);
    return o;
  }

 private:
  keying::KeySessionOptions options_;
  std::string options_file_;
  double threshold_ = 0;
  bool no_auto_tune_ = false;
  bool no_previews_ = false;
};

}  // namespace

HULLCAP_STAGE(key, "chroma-key silhouettes of every camera (<session>/silhouettes)", KeyStageCommand);

}  // namespace hullcap::app
