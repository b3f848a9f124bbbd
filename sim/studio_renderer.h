// Renders the performer in a blue-screen studio through any rig camera (intrinsics and distortion
// honoured exactly), with the true binary silhouette alongside.
#pragma once

#include "rigs/camera.h"
#include "rigs/rig.h"
#include "sim/performer.h"

#include <opencv2/core/mat.hpp>

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace hullcap::sim {

// The kind of shadow the performer leaves on the floor (docs/simulator.md, "Rendering").
enum class ShadowStyle {
  kSoft,  // a soft contact shadow under the feet (Gaussian footprints) and a faint wide one under the body
  kHard,  // hard and dark: a sharp dark footprint under and around each foot (as from an overhead key
          // light) and the body's cast shadows from two key lights, short penumbrae, 40-75 % darker floor
};
const char* ShadowStyleName(ShadowStyle style);      // "soft", "hard"
ShadowStyle ParseShadowStyle(const std::string& name);  // throws InputError

struct StudioOptions {
  bool uneven_lighting = true;   // gradient and vignetting on the blue floor and walls
  bool contact_shadow = true;    // shadows on the floor under and around the performer (of `shadows` kind)
  ShadowStyle shadows = ShadowStyle::kSoft;
  double light_gradient = 1.0;   // strength of the floor's and the wall's light gradients (with uneven
                                 // lighting), 0 .. 2; 1 = the default studio, 2 = a badly lit one
  bool blue_spill = true;        // slight blue spill along the body's outline
  double noise_sigma = 2.0;      // sensor noise, 8-bit levels (0 = off)
  int motion_blur_samples = 0;   // 0/1 = off; n sub-frame poses averaged when > 1
  double shutter = 0.5;          // exposure as a fraction of the frame interval (for motion blur)
  double lens_blur_sigma = 0.5;  // optical blur of the lens, pixels (0 = off); true masks stay sharp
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

  // Motion blur: the image averages the poses (sub-frame samples across the shutter, in time
  // order); the true mask is the middle pose's. One pose renders like Render().
  RenderedView RenderShutter(int camera, const Performer& performer, const std::vector<SimPose>& poses,
                             std::uint64_t noise_seed) const;
  std::vector<RenderedView> RenderFramesetShutter(const Performer& performer, const std::vector<SimPose>& poses,
                                                  std::uint64_t noise_seed) const;

  const Rig& rig() const { return rig_; }
  const StudioOptions& options() const { return options_; }

  struct Scene;  // one posed body, shared by the cameras of a frameset (defined in the .cpp)

 private:
  struct CameraCache;
  const CameraCache& Cache(int camera) const;
  RenderedView RenderScenes(int camera, const std::vector<Scene>& scenes, std::uint64_t noise_seed) const;
  Rig rig_;
  StudioOptions options_;
  std::shared_ptr<std::vector<std::unique_ptr<CameraCache>>> caches_;
  std::shared_ptr<std::vector<std::once_flag>> cache_once_;
};

}  // namespace hullcap::sim
