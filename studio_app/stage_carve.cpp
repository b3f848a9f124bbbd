// The carve stage on the command line: its options, for `hullcap carve` and `hullcap batch`.
#include "studio_app/stage_registry.h"

#include "carve/carve_stage.h"
#include "session/session.h"

namespace hullcap::app {
namespace {

class CarveStageCommand final : public StageCommand {
 public:
  void AddOptions(StageOptions& o) override {
    SessionCarveOptions& c = options_;
    o.Option("--voxel", c.carve.voxel_size, "Voxel edge in metres (0.005 for scans)");
    o.Option("--tolerate", c.carve.max_rejections,
             "Keep voxels rejected by at most this many cameras (1 survives one bad silhouette)");
    o.Option("--min-views", c.carve.min_views, "Cameras that must see a voxel");
    o.Option("--threshold", c.carve.accept_threshold, "Silhouette value (bilinear, 0..1) at which a camera accepts a voxel centre");
    o.Option("--dilate", c.carve.dilate_pixels, "Dilate silhouettes by this many pixels first");
    o.Option("--carver", carver_, "octree or dense (the slow reference)");
    o.Option("--first", c.first_frame, "First frame (-1 = the session's first)");
    o.Option("--count", c.frame_count, "Number of frames (-1 = all)");
    o.SessionPath("--out", c.out_dir, "Output folder (default <session>/hulls)");
    o.Flag("--obj", c.write_obj, "Also write each mesh as <frame>.obj");
    o.Flag("--no-mesh", no_mesh_, "Write no meshes (occupancy and surface points only)");
  }

  std::shared_ptr<FrameStage> Make(std::shared_ptr<const Session> session, const distributed::RunOptions&,
                                   const StageWarning&) override {
    return std::make_shared<CarveStage>(std::move(session), Options());
  }

  // The options as parsed (the carver's name and --no-mesh applied).
  SessionCarveOptions Options() const {
    SessionCarveOptions c = options_;
    c.carve.carver = ParseCarverKind(carver_);
    if (no_mesh_) {
      c.carve.mesh = false;
      c.write_ply = c.write_obj = false;
    }
    return c;
  }

 private:
  SessionCarveOptions options_;
  std::string carver_ = "octree";
  bool no_mesh_ = false;
};

}  // namespace

HULLCAP_STAGE(carve, "visual hulls from the silhouettes (<session>/hulls)", CarveStageCommand);

}  // namespace hullcap::app
