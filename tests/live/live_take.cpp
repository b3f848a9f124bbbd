#include "tests/live/live_take.h"

#include "carve/hull_surface.h"
#include "rigs/ring_rig.h"
#include "session/occupancy_io.h"
#include "sim/occupancy.h"
#include "sim/simulate.h"
#include "skeleton/template_io.h"
#include "tests/bench/icp_bench_support.h"

namespace hullcap::testing {

Rig LiveTakeRig() {
  RingRigOptions ro;
  ro.width = 320;
  ro.height = 240;
  ro.cameras_per_ring = 4;
  ro.name = "ring8_320x240";
  return MakeRingRig(ro);
}

namespace {

// The true template of a performer: its skeleton in the scan pose with the hull of that pose.
void SaveTrueTemplate(const sim::PerformerOptions& options, const std::string& path) {
  const sim::Performer performer{options};
  const sim::SimPose scan = sim::MotionPose(sim::Motion::kScanPose, performer, 0);
  OccupancyGrid occ;
  occ.grid = VoxelGrid::Over(CaptureVolume{}, 0.01);
  occ.occupied = sim::TrueOccupancy(performer.PosedMesh(scan), occ.grid);
  const SurfaceCloud surface = ExtractSurface(occ);
  SaveTemplate(bench::GroundTruthTemplate(performer, scan, surface.points, surface.normals, "true scan"), path);
}

}  // namespace

std::string MakeOtherBodyTemplate(const std::filesystem::path& path) {
  sim::PerformerOptions o;
  o.height = 2.0;
  o.build = 1.0;
  o.seed = 7;
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
  SaveTrueTemplate(o, path.string());
  return path.string();
}

LiveTake MakeLiveTake(const std::filesystem::path& dir, int frame_count) {
  std::filesystem::create_directories(dir);
  LiveTake take;
  take.frame_count = frame_count;
  take.template_path = (dir / "template.json").string();
  SaveTrueTemplate(sim::PerformerOptions{}, take.template_path);

  sim::SimulateOptions so;
  so.out_dir = (dir / "take").string();
  so.rig = LiveTakeRig();
  so.motion = sim::Motion::kGestures;
  so.first_frame = take.first_frame;
  so.frame_count = frame_count;
  so.clean_plate_frames = 4;
  so.truth_voxel_size = 0;  // the live path is compared with the offline stages, not with the truth
  so.write_true_silhouettes = false;
  sim::Simulate(so);
  take.session_dir = so.out_dir;
  return take;
}

}  // namespace hullcap::testing
