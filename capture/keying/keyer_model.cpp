#include "capture/keying/keyer_model.h"

#include "common/input_error.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

namespace hullcap::keying {

namespace {
// std::lround (half away from zero) without the library call, for the model's non-negative values;
// anything else goes to std::lround.
long RoundHalfAway(double v) {
  if (!(v >= 0.0 && v < 2147483647.0)) return std::lround(v);
  const long r = long(v);  // truncation; v - r is exact here
  return v - double(r) >= 0.5 ? r + 1 : r;
}
}  // namespace

const char* ToString(KeyerMode mode) {
  return mode == KeyerMode::kCombined ? "combined" : "chroma_only";
}

KeyerModel KeyerModel::Build(const std::string& camera, int width, int height, const CleanPlateStats& stats,
                             const KeyerOptions& options, const cv::Mat& hard_shadow_region) {
  const std::string error = options.Check();
  if (!error.empty()) throw InputError("camera " + camera + ": " + error);
  if (width <= 0 || height <= 0)
    throw InputError("camera " + camera + ": image size " + std::to_string(width) + "x" + std::to_string(height) +
                     " is not positive");
  auto d = std::make_shared<Data>();
  d->camera = camera;
  d->width = width;
  d->height = height;
  d->options = options;
  d->warnings = stats.warnings;
  d->chroma = std::make_shared<const ChromaTable>(options.chroma);

  const auto q8 = [](double v) { return int(std::lround(256.0 * v)); };
  d->alpha_min_q = q8(options.shadow.alpha_min);
  d->hard_alpha_min_q = q8(options.shadow.hard_alpha_min);
  d->alpha_max_q = q8(options.shadow.alpha_max);
  d->chroma_scale_q = q8(options.shadow.chroma_threshold / options.stat.threshold);
  d->chroma_fraction_q = q8(options.shadow.chroma_fraction);
  d->near_scale_q = q8(options.stat.near_threshold / options.stat.threshold);
  d->edge_drop_q = options.shadow.edge_radius > 0 ? q8(options.shadow.edge_alpha_drop) : -1;
  if (!hard_shadow_region.empty()) {
    if (hard_shadow_region.cols != width || hard_shadow_region.rows != height || hard_shadow_region.type() != CV_8UC1) {
      d->warnings.push_back("camera " + camera + ": the hard-shadow region is not a " + std::to_string(width) + "x" +
                            std::to_string(height) + " 8-bit mask; hard shadows are looked for everywhere");
    } else {
      d->hard_shadow_region.resize(std::size_t(width) * height);
      for (int y = 0; y < height; ++y)
        std::copy_n(hard_shadow_region.ptr<std::uint8_t>(y), width, d->hard_shadow_region.data() + std::size_t(y) * width);
    }
  }

  const bool size_ok = !stats.empty() && stats.width() == width && stats.height() == height &&
                       stats.mean.type() == CV_32FC3 && stats.stddev.type() == CV_32FC3;
  if (!stats.empty() && !size_ok) {
    d->warnings.push_back("camera " + camera + ": the clean plate is " + std::to_string(stats.width()) + "x" +
                          std::to_string(stats.height()) + " but the camera is " + std::to_string(width) + "x" +
                          std::to_string(height) + "; falling back to pure chroma keying");
  } else if (stats.empty()) {
    d->warnings.push_back("camera " + camera +
                          ": no clean plate; falling back to pure chroma keying (shadows on the floor and dark "
                          "blue clothing will be keyed less accurately)");
  }
  if (!size_ok) {
    d->mode = KeyerMode::kChromaOnly;
    return KeyerModel(std::move(d));
  }
  d->mode = KeyerMode::kCombined;
  d->clean_plate_frames = stats.frames;
  if (stats.frames < options.stat.min_clean_plates)
    d->warnings.push_back("camera " + camera + ": only " + std::to_string(stats.frames) +
                          " clean-plate frames (at least " + std::to_string(options.stat.min_clean_plates) +
                          " recommended); the noise model is rough");

  const std::size_t n = std::size_t(width) * height;
  d->mean_bgr.resize(3 * n);
  d->tol_bgr.resize(3 * n);
  d->inv_sum.resize(n);
  const double t = options.stat.threshold;
  const cv::Mat sigma_image = EffectiveSigma(stats, options.stat);
  std::vector<double> row_brightness(height, 0.0);
  tbb::parallel_for(0, height, [&](int y) {
    const float* m = stats.mean.ptr<float>(y);
    const float* s = sigma_image.ptr<float>(y);
    const std::size_t row = std::size_t(y) * width;
    std::uint8_t* mean_out = d->mean_bgr.data() + 3 * row;
    std::uint8_t* tol_out = d->tol_bgr.data() + 3 * row;
    double bright = 0;
    for (int x = 0; x < width; ++x) {
      int sum = 0;
      for (int c = 0; c < 3; ++c) {
        const double mean = std::clamp(double(m[3 * x + c]), 0.0, 255.0);
        const double sigma = s[3 * x + c];
        mean_out[3 * x + c] = std::uint8_t(RoundHalfAway(mean));
        tol_out[3 * x + c] = std::uint8_t(std::clamp<long>(RoundHalfAway(t * sigma), 1, 255));
        sum += mean_out[3 * x + c];
        bright += mean;
      }
      // 2^20 / sum in 16 bits: sums below 17 (a black plate pixel) are treated as 17.
      d->inv_sum[row + x] = std::uint16_t(std::min<long>(65535, RoundHalfAway(double(1 << 20) / std::max(sum, 17))));
    }
    row_brightness[y] = bright / (3.0 * width);
  });
  double total = 0;
  for (double b : row_brightness) total += b;
  d->plate_brightness = total / height;
  return KeyerModel(std::move(d));
}

cv::Mat HardShadowRegion(const Camera& camera, const CaptureVolume& volume, double reach) {
  if (!(reach > 0)) return cv::Mat();
  const int W = camera.width, H = camera.height, step = 4;
  cv::Mat region(H, W, CV_8UC1, cv::Scalar(0));
  const Eigen::Vector3d C = camera.Centre();
  const double x0 = volume.min.x() - reach, x1 = volume.max.x() + reach;
  const double y0 = volume.min.y() - reach, y1 = volume.max.y() + reach;
  tbb::parallel_for(0, (H + step - 1) / step, [&](int by) {
    for (int bx = 0; bx < (W + step - 1) / step; ++bx) {
      const int u = std::min(W - 1, bx * step + step / 2), v = std::min(H - 1, by * step + step / 2);
      const Eigen::Vector3d d = camera.PixelRay(Eigen::Vector2d(u, v));
      if (!(d.z() < 0) || !(C.z() > 0)) continue;
      const Eigen::Vector3d hit = C - (C.z() / d.z()) * d;
      if (hit.x() < x0 || hit.x() > x1 || hit.y() < y0 || hit.y() > y1) continue;
      region(cv::Rect(bx * step, by * step, std::min(step, W - bx * step), std::min(step, H - by * step))).setTo(255);
    }
  });
  return region;
}

}  // namespace hullcap::keying
