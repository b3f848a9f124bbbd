#include "capture/keying/clean_plate_stats.h"

#include "capture/keying/keyer_options.h"

#include <opencv2/imgproc.hpp>
#include <tbb/parallel_for.h>

#include <cmath>

namespace hullcap::keying {

CleanPlateAccumulator::CleanPlateAccumulator(std::string camera, int width, int height)
    : camera_(std::move(camera)), width_(width), height_(height),
      sum_(std::size_t(width) * height * 3, 0u), sum_sq_(std::size_t(width) * height * 3, 0u) {}

bool CleanPlateAccumulator::Add(const cv::Mat& bgr) {
  const int k = offered_++;
  const std::string what = "camera " + camera_ + ", clean-plate frame " + std::to_string(k) + ": ";
  if (bgr.empty()) {
    warnings_.push_back(what + "missing or unreadable; skipped");
    return false;
  }
  if (bgr.type() != CV_8UC3) {
    warnings_.push_back(what + "not an 8-bit colour image; skipped");
    return false;
  }
  if (bgr.cols != width_ || bgr.rows != height_) {
    warnings_.push_back(what + "is " + std::to_string(bgr.cols) + "x" + std::to_string(bgr.rows) + ", the camera is " +
                        std::to_string(width_) + "x" + std::to_string(height_) + "; skipped");
    return false;
  }
  if (frames_ >= kMaxCleanPlateFrames) {
    warnings_.push_back(what + "beyond the " + std::to_string(kMaxCleanPlateFrames) + " frames the statistics hold; skipped");
    return false;
  }
  tbb::parallel_for(0, height_, [&](int y) {
    const std::uint8_t* p = bgr.ptr<std::uint8_t>(y);
    std::uint32_t* s = sum_.data() + std::size_t(y) * width_ * 3;
    std::uint32_t* q = sum_sq_.data() + std::size_t(y) * width_ * 3;
    for (int i = 0; i < width_ * 3; ++i) {
      const std::uint32_t v = p[i];
      s[i] += v;
      q[i] += v * v;
    }
  });
  ++frames_;
  return true;
}

CleanPlateStats CleanPlateAccumulator::Finish() const {
  CleanPlateStats out;
  out.frames = frames_;
  out.warnings = warnings_;
  if (frames_ == 0) return out;
  out.mean.create(height_, width_, CV_32FC3);
  out.stddev.create(height_, width_, CV_32FC3);
  const double n = frames_;
  tbb::parallel_for(0, height_, [&](int y) {
    float* m = out.mean.ptr<float>(y);
    float* sd = out.stddev.ptr<float>(y);
    const std::uint32_t* s = sum_.data() + std::size_t(y) * width_ * 3;
    const std::uint32_t* q = sum_sq_.data() + std::size_t(y) * width_ * 3;
    for (int i = 0; i < width_ * 3; ++i) {
      const double mean = double(s[i]) / n;
      const double var = std::max(0.0, double(q[i]) / n - mean * mean);
      m[i] = float(mean);
      sd[i] = float(std::sqrt(var));
    }
  });
  return out;
}

cv::Mat EffectiveSigma(const CleanPlateStats& stats, const StatisticalOptions& o) {
  if (stats.empty()) return cv::Mat();
  cv::Mat var = stats.stddev.mul(stats.stddev);
  if (o.sigma_pool_radius > 0) {
    cv::Mat local;
    const int k = 2 * o.sigma_pool_radius + 1;
    cv::blur(var, local, cv::Size(k, k), cv::Point(-1, -1), cv::BORDER_REFLECT);
    var = 0.5 * var + 0.5 * local;
  }
  cv::Mat sigma;
  cv::sqrt(var, sigma);
  sigma *= o.noise_gain;
  cv::max(sigma, cv::Scalar::all(o.sigma_floor), sigma);
  return sigma;
}

CleanPlateStats ComputeCleanPlateStats(const std::string& camera, int width, int height,
                                       const std::vector<cv::Mat>& plates) {
  CleanPlateAccumulator acc(camera, width, height);
  for (const cv::Mat& p : plates) acc.Add(p);
  return acc.Finish();
}

}  // namespace hullcap::keying
