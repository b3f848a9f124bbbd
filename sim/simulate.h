// Writes simulated sessions in the interchange format with ground truth beside them
// (docs/simulator.md, docs/formats.md "Ground truth").
#pragma once

#include "rigs/rig.h"
#include "sim/motion.h"
#include "sim/performer.h"
#include "sim/studio_renderer.h"

#include <functional>
#include <memory>
#include <string>

namespace hullcap::sim {

struct RetargetedClip;  // sim/mocap_retarget.h

struct SimulateOptions {
  std::string out_dir;             // session folder to create
  Rig rig;                         // cameras to render through
  PerformerOptions performer;
  Motion motion = Motion::kGestures;
  // When set, this motion-capture clip drives the performer instead of `motion` (LoadMocapClip,
  // sim/mocap_retarget.h); frame_count -1 is then the clip's length.
  std::shared_ptr<const RetargetedClip> mocap;
  ScanPoseOptions scan_pose;       // how the scan pose is held (motion == kScanPose)
  int frame_count = -1;            // -1 = the motion's default
  int first_frame = 0;
  double fps = 30.0;
  int clean_plate_frames = 20;     // 0 = none
  StudioOptions studio;
  std::uint64_t seed = 1;          // noise seed; same options and seed give byte-identical files
  double truth_voxel_size = 0.01;  // metres; 0 = no true occupancy written
  bool write_true_silhouettes = true;
  std::string Check() const;
};

struct SimulateResult {
  std::string session_dir;
  int frames_written = 0;
  int clean_plate_frames = 0;
  double seconds = 0;
};

// progress(done, total) is called after each frameset.
SimulateResult Simulate(const SimulateOptions& options,
                        const std::function<void(int, int)>& progress = nullptr);

}  // namespace hullcap::sim
