// The camera grid of the live window: every camera's image downscaled into one picture, its
// silhouette tinted, so that one texture upload a frame shows the whole rig (live_window.h).
#pragma once

#include <opencv2/core/mat.hpp>

#include <string>
#include <vector>

namespace hullcap::app {

struct CameraMosaicOptions {
  int tile_width = 160;   // pixels per camera image; the height keeps the first image's aspect
  int columns = 0;        // cameras per row; 0 = as square a grid as the cameras make (4 for 16)
  double tint = 0.55;     // how much of the silhouette colour replaces a foreground pixel, 0..1
  std::string Check() const;  // empty when valid, else a sentence naming the field
};

// The silhouette tint (BGR): a magenta the keyed backgrounds and bodies do not have.
inline const cv::Scalar kSilhouetteTintBgr(255, 0, 255);

// One BGR picture of columns x rows tiles (rig order, left to right, top to bottom). A camera
// without an image is a dark tile; one without a mask is shown untinted. `masks` may be shorter
// than `images` (none yet). Empty when there are no images.
cv::Mat ComposeCameraMosaic(const std::vector<cv::Mat>& images, const std::vector<cv::Mat>& masks,
                            const CameraMosaicOptions& options);

}  // namespace hullcap::app
