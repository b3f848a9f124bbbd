#include "capture/keying/clean_plate_stats.h"

#include "capture/keying/keyer_options.h"

#include <opencv2/imgproc.hpp>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>

namespace hullcap::keying {

namespace {
// Why plate k of a camera cannot be used (a warning), or "" when it can; `taken` plates are in already.
std::string PlateProblem(const std::string& camera, int k, const cv::Mat& bgr, int width, int height, int taken) {
  const std::string what = "camera " + camera + ", clean-plate frame " + std::to_string(k) + ": ";
  if (bgr.empty()) return what + "missing or unreadable; skipped";
  if (bgr.type() != CV_8UC3) return what + "not an 8-bit colour image; skipped";
  if (bgr.cols != width || bgr.rows != height)
    return what + "is " + std::to_string(bgr.cols) + "x" + std::to_string(bgr.rows) + ", the camera is " +
           std::to_string(width) + "x" + std::to_string(height) + "; skipped";
  if (taken >= kMaxCleanPlateFrames)
    return what + "beyond the " + std::to_string(kMaxCleanPlateFrames) + " frames the statistics hold; skipped";
  return "";
}

// One row's mean and population sigma from its exact integer sums over n plates.
void RowMeanAndSigma(const std::uint32_t* s, const std::uint32_t* q, std::size_t count, double n, float* m, float* sd) {
  for (std::size_t i = 0; i < count; ++i) {
    const double mean = double(s[i]) / n;
    const double var = std::max(0.0, double(q[i]) / n - mean * mean);
    m[i] = float(mean);
    sd[i] = float(std::sqrt(var));
  }
}
}  // namespace

CleanPlateAccumulator::CleanPlateAccumulator(std::string camera, int width, int height)
    : camera_(std::move(camera)), width_(width), height_(height),
      sum_(std::size_t(width) * height * 3, 0u), sum_sq_(std::size_t(width) * height * 3, 0u) {}

bool CleanPlateAccumulator::Add(const cv::Mat& bgr) {
  std::string problem = PlateProblem(camera_, offered_++, bgr, width_, height_, frames_);
  if (!problem.empty()) {
    warnings_.push_back(std::move(problem));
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
    const std::size_t row = std::size_t(width_) * 3;
    RowMeanAndSigma(sum_.data() + std::size_t(y) * row, sum_sq_.data() + std::size_t(y) * row, row, n,
                    out.mean.ptr<float>(y), out.stddev.ptr<float>(y));
  });
  return out;
}

cv::Mat EffectiveSigma(const CleanPlateStats& stats, const StatisticalOptions& o) {
  if (stats.empty()) return cv::Mat();
  cv::Mat var = stats.stddev.mul(stats.stddev);
  cv::Mat local;
  if (o.sigma_pool_radius > 0) {
    const int k = 2 * o.sigma_pool_radius + 1;
    cv::blur(var, local, cv::Size(k, k), cv::Point(-1, -1), cv::BORDER_REFLECT);
  }
  // Pooling, root, gain and floor in one pass, in float as OpenCV's addWeighted, sqrt, convertTo
  // and max compute them one after another (halving is exact, so fused or not the sum rounds once).
  cv::Mat sigma(var.size(), CV_32FC3);
  const float gain = float(o.noise_gain), floor = float(o.sigma_floor);
  const bool pooled = !local.empty();
  const int n = var.cols * 3;
  tbb::parallel_for(tbb::blocked_range<int>(0, var.rows, 16), [&](const tbb::blocked_range<int>& rows) {
    for (int y = rows.begin(); y < rows.end(); ++y) {
      const float* v = var.ptr<float>(y);
      const float* l = pooled ? local.ptr<float>(y) : nullptr;
      float* out = sigma.ptr<float>(y);
      for (int i = 0; i < n; ++i) {
        const float pooled_var = l ? 0.5f * v[i] + 0.5f * l[i] : v[i];
        out[i] = std::max(std::sqrt(pooled_var) * gain, floor);
      }
    }
  });
  return sigma;
}

CleanPlateStats ComputeCleanPlateStats(const std::string& camera, int width, int height,
                                       const std::vector<cv::Mat>& plates) {
  std::vector<const cv::Mat*> used;
  std::vector<std::string> warnings;
  for (std::size_t k = 0; k < plates.size(); ++k) {
    std::string problem = PlateProblem(camera, int(k), plates[k], width, height, int(used.size()));
    if (problem.empty())
      used.push_back(&plates[k]);
    else
      warnings.push_back(std::move(problem));
  }
  CleanPlateStats out;
  out.frames = int(used.size());
  out.warnings = std::move(warnings);
  if (used.empty()) return out;
  out.mean.create(height, width, CV_32FC3);
  out.stddev.create(height, width, CV_32FC3);
  // Row by row, every plate into a row's sums that stay in the cache, then that row's mean and
  // sigma: the accumulator's integer sums and its RowMeanAndSigma, without its two image-sized
  // arrays going through memory once per plate.
  const double n = double(used.size());
  const std::size_t row = std::size_t(width) * 3;
  tbb::parallel_for(tbb::blocked_range<int>(0, height, 8), [&](const tbb::blocked_range<int>& rows) {
    std::vector<std::uint32_t> s(row), q(row);
    for (int y = rows.begin(); y < rows.end(); ++y) {
      std::fill(s.begin(), s.end(), 0u);
      std::fill(q.begin(), q.end(), 0u);
      for (const cv::Mat* plate : used) {
        const std::uint8_t* p = plate->ptr<std::uint8_t>(y);
        for (std::size_t i = 0; i < row; ++i) {
          const std::uint32_t v = p[i];
          s[i] += v;
          q[i] += v * v;
        }
      }
      RowMeanAndSigma(s.data(), q.data(), row, n, out.mean.ptr<float>(y), out.stddev.ptr<float>(y));
    }
  });
  return out;
}

}  // namespace hullcap::keying
