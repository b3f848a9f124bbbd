// One frame's silhouettes as the stages after keying take them, in memory: what the keyer hands to
// the carver in the live studio, and what the carver reads back from silhouettes/ offline.
#pragma once

#include <opencv2/core/mat.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace hullcap {

struct SilhouetteSet {
  int frame = 0;
  // Per rig camera (rig order): CV_8UC1, 255 = foreground; empty when the camera is unknown.
  std::vector<cv::Mat> masks;
  // Per rig camera: why it is unknown for this frame ("missing", "flagged by the keyer: dark (...)",
  // "wrong size 320x240", ...); empty when its mask is usable.
  std::vector<std::string> unknown;
};

// Why the keyer's flags make a silhouette unusable, as the carver reports it: "flagged by the
// keyer: <unusable flag names, comma-separated>[ (<the keyer's warning>)]"; empty when usable.
std::string KeyerFlagReason(std::uint32_t flags, const std::string& warning);

}  // namespace hullcap
