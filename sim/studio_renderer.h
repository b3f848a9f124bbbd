// Renders the performer in a blue-screen studio through any rig camera (intrinsics and distortion
// honoured exactly), with the true binary silhouette alongside.
#pragma once

#include "rigs/camera.h"
#include "rigs/rig.h"
#include "sim/performer.h"

#include <opencv2/core/mat.hpp>

#include <cstdint>
#include <vector>

namespace hullcap::sim {

struct StudioOptions {
  bool uneven_lighting = true;   // gradient and vignetting on the blue floor and walls
  bool contact_shadow = true;    // soft shadow under the feet
  bool blue_spill = true;        // slight blue spill along the body's outline
  double noise_sigma = 2.0;      // sensor noise, 8-bit levels (0 = off)
  int motion_blur_samples = 0;   // 0/1 = off; n sub-frame poses averaged when > 1
  std::string Check() const;
};

struct RenderedView {
  cv::Mat image;      // CV_8UC3 BGR, the camera's size
  cv::Mat true_mask;  // CV_8UC1, 255 where the performer's body covers the pixel centre, else 0
};

class StudioRenderer {
 public:
  StudioRenderer(const Rig& rig, const StudioOptions& options);
  // One view of the posed performer. `noise_seed` makes the sensor noise reproducible.
  RenderedView Render(int camera, const Performer& performer, const SimPose& pose, std::uint64_t noise_seed) const;
  // All cameras of the rig (parallel).
  std::vector<RenderedView> RenderFrameset(const Performer& performer, const SimPose& pose,
                                           std::uint64_t noise_seed) const;
  // The empty studio (clean plate), k-th frame (fresh noise per k).
  cv::Mat RenderCleanPlate(int camera, std::uint64_t noise_seed) const;

 private:
  Rig rig_;
  StudioOptions options_;
};

}  // namespace hullcap::sim
