// Generator of ring-shaped studio rigs: cameras on horizontal rings around the capture volume, all
// looking at its centre, each with the longest focal length that still shows the whole volume.
// rigs/studio16.json and rigs/studio16_640x480.json are outputs of this generator.
#pragma once

#include "rigs/rig.h"

#include <string>
#include <vector>

namespace hullcap {

struct RingRigOptions {
  std::string name = "studio16";
  CaptureVolume capture_volume;                 // metres
  std::vector<double> ring_heights{0.8, 2.2};   // camera heights, metres
  int cameras_per_ring = 8;
  double radius = 3.5;                          // horizontal distance from the volume centre, metres
  double look_at_height = 1.0;                  // height of the point every camera aims at, metres
  int width = 1280, height = 1024;              // pixels
  double margin = 0.04;                         // fraction of the image kept free around the volume
  // Lens distortion of camera i: base values, varied slightly per camera so no two are equal.
  double k1 = -0.08, k2 = 0.03, p1 = 0.0005, p2 = -0.0003, k3 = 0.0;
  std::string serial_prefix = "HC16-";

  // Empty when valid; otherwise a sentence naming the field.
  std::string Check() const;
};

Rig MakeRingRig(const RingRigOptions& options);

}  // namespace hullcap
