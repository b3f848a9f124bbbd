// PNG encoding of 8-bit single-channel images (silhouettes): rows unfiltered, zlib at the level
// asked, with its run-length strategy at the fast levels (1..kGreyPngRunLengthMaxLevel). OpenCV's
// encoder tries every row filter on every row, which for a mask of flat runs costs five times the
// compression itself; the file is an ordinary 8-bit grey PNG, the pixels the same.
#pragma once

#include <opencv2/core/mat.hpp>

#include <cstdint>
#include <vector>

namespace hullcap {

inline constexpr int kGreyPngRunLengthMaxLevel = 3;

// grey: CV_8UC1, not empty. compression: zlib level 0..9. Throws InputError otherwise.
std::vector<std::uint8_t> EncodeGreyPng(const cv::Mat& grey, int compression);

}  // namespace hullcap
