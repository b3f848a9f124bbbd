// What the live window shows of one processed frame, taken from the pipeline's LiveFrame on the
// track thread: only cheap copies (the surface points, a few joint positions) and shared images, so
// handing it over costs the pipeline next to nothing (live_window.h).
#pragma once

#include "live/live_pipeline.h"

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace hullcap {
class KinematicModel;
}

namespace hullcap::app {

struct LiveViewFrame {
  long long sequence = 0;
  int frame = 0;
  bool flagged = false;
  std::string status;   // the fit's: "ok", "poor", "failed"
  std::string problem;  // why a stage gave no result, or the fit's reason; "" when ok
  std::vector<Eigen::Vector3f> points;  // the hull's surface, world metres
  std::vector<Eigen::Vector3d> joints;  // the fitted joint centres (empty when the fit gave no pose)
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> bones;  // proximal, distal
  std::vector<cv::Mat> masks;                 // silhouettes per rig camera (shared, not copied)
  std::shared_ptr<const Frameset> images;     // the camera images (null when not kept)
};

LiveViewFrame MakeLiveViewFrame(const live::LiveFrame& f, const KinematicModel& model);

}  // namespace hullcap::app
