// Per-pixel statistics of the empty studio (the clean plate): mean and standard deviation of each
// colour channel over k frames, as in the background model of Park & Aggarwal's view-and-model-based
// tracker (the paper uses >= 20 frames; so do we by default). Computed in B, G, R rather than the
// paper's HSV: sensor noise is additive per RGB channel, while hue noise explodes in dark pixels.
#pragma once

#include <opencv2/core/mat.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace hullcap::keying {

struct CleanPlateStats {
  cv::Mat mean;    // CV_32FC3, B G R, 8-bit levels
  cv::Mat stddev;  // CV_32FC3, B G R, 8-bit levels (population standard deviation)
  int frames = 0;  // clean-plate frames accumulated
  std::vector<std::string> warnings;  // e.g. plates skipped for their size

  bool empty() const { return frames == 0; }
  int width() const { return mean.cols; }
  int height() const { return mean.rows; }
};

// Accumulates CV_8UC3 clean-plate frames of one camera. Frames of another size or type are skipped
// with a warning naming `camera` and the plate index; so are frames beyond kMaxCleanPlateFrames.
// The most frames the integer sums hold exactly (kMaxCleanPlateFrames x 255^2 < 2^32).
inline constexpr int kMaxCleanPlateFrames = 65000;

class CleanPlateAccumulator {
 public:
  CleanPlateAccumulator(std::string camera, int width, int height);
  // Returns false (and records a warning) when the frame is empty, of another size or not 8-bit BGR.
  bool Add(const cv::Mat& bgr);
  int frames() const { return frames_; }
  CleanPlateStats Finish() const;

 private:
  std::string camera_;
  int width_, height_;
  int frames_ = 0;
  int offered_ = 0;
  // Per pixel and channel, exact integers: half the memory of doubles (a camera's accumulator is
  // touched once per plate, so its size is what costs), and the same mean and sigma as summing in
  // double, whose sums of integers below 2^53 are exact too.
  std::vector<std::uint32_t> sum_, sum_sq_;
  std::vector<std::string> warnings_;
};

// The sigma the keyer uses (CV_32FC3): pooled with the neighbourhood, times noise_gain, floored
// (StatisticalOptions). Empty when `stats` is.
struct StatisticalOptions;
cv::Mat EffectiveSigma(const CleanPlateStats& stats, const StatisticalOptions& options);

CleanPlateStats ComputeCleanPlateStats(const std::string& camera, int width, int height,
                                       const std::vector<cv::Mat>& plates);

}  // namespace hullcap::keying
