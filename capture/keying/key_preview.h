// Overlay preview of a keyed frame for an operator: the background dimmed, the silhouette's
// outline drawn, and the flags written on flagged frames.
#pragma once

#include <opencv2/core/mat.hpp>

#include <cstdint>
#include <string>

namespace hullcap::keying {

// `image` CV_8UC3; `mask` CV_8UC1 of the same size or empty (then only the flags are drawn).
cv::Mat MakeKeyPreview(const cv::Mat& image, const cv::Mat& mask, std::uint32_t flags, const std::string& label);

}  // namespace hullcap::keying
