// Deterministic synthetic studio frames for capture tests: every pixel depends on the camera, the
// frame and its position, so a frame recorded under the wrong camera or frame number, shifted or
// with a single wrong byte, never matches.
#pragma once

#include <opencv2/core/mat.hpp>

#include <cstdint>

namespace hullcap::capture::testing {

inline cv::Mat SyntheticFrame(int camera, std::uint64_t seq, int width, int height) {
  cv::Mat m(height, width, CV_8UC3);
  const std::uint32_t k = std::uint32_t(seq) * 2654435761u ^ std::uint32_t(camera) * 40503u;
  for (int y = 0; y < height; ++y) {
    auto* row = m.ptr<std::uint8_t>(y);
    for (int x = 0; x < width; ++x) {
      std::uint32_t h = (std::uint32_t(x) * 73856093u) ^ (std::uint32_t(y) * 19349663u) ^ k;
      h ^= h >> 13;
      h *= 0x5bd1e995u;
      h ^= h >> 15;
      row[3 * x + 0] = std::uint8_t(h);
      row[3 * x + 1] = std::uint8_t(h >> 8);
      row[3 * x + 2] = std::uint8_t(h >> 16);
    }
  }
  return m;
}

}  // namespace hullcap::capture::testing
