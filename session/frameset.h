// One frameset in memory: every camera's image of one frame, as the keyer takes it. Cameras deliver
// it live (capture/), a session's frames/ folder offline (keying's file source reads it).
#pragma once

#include <opencv2/core/mat.hpp>

#include <string>
#include <vector>

namespace hullcap {

struct FrameImage {
  cv::Mat image;          // CV_8UC3 BGR of the camera's size; empty when there is none
  std::string problem;    // why there is no (usable) image: a sentence naming camera and frame; "" = ok
  bool wrong_size = false;  // the file claimed another size than the rig's (it was not decoded)
};

struct Frameset {
  int frame = 0;
  std::vector<FrameImage> cameras;  // rig order
};

}  // namespace hullcap
