// The clean plate's statistics (capture/keying/clean_plate_stats.h): the all-at-once computation
// gives the accumulator's mean, sigma and warnings exactly, and both match a double-precision
// reading pixel by pixel.
#include "capture/keying/clean_plate_stats.h"

#include "capture/keying/keyer_options.h"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstring>
#include <random>

namespace hullcap::keying {
namespace {

std::vector<cv::Mat> RandomPlates(int count, int width, int height, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<cv::Mat> plates;
  for (int k = 0; k < count; ++k) {
    cv::Mat p(height, width, CV_8UC3);
    // Mostly a noisy screen colour, with pixels at the extremes (0 and 255) to test the sums' range.
    std::normal_distribution<double> noise(0.0, 3.0 + k % 3);
    std::uniform_int_distribution<int> pick(0, 40);
    for (int y = 0; y < height; ++y) {
      std::uint8_t* r = p.ptr<std::uint8_t>(y);
      for (int i = 0; i < width * 3; ++i) {
        const int roll = pick(rng);
        const double base = 60.0 + 80.0 * (i % 3) + 0.2 * y;
        r[i] = roll == 0 ? 0 : roll == 1 ? 255 : std::uint8_t(std::clamp(std::lround(base + noise(rng)), 0L, 255L));
      }
    }
    plates.push_back(p);
  }
  return plates;
}

void ExpectSameMat(const cv::Mat& a, const cv::Mat& b) {
  ASSERT_EQ(a.type(), b.type());
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
}

TEST(CleanPlateStats, AllAtOnceEqualsTheAccumulatorAndADoubleReading) {
  const int w = 37, h = 23;  // rows of odd length, blocks of rows that do not divide the height
  std::vector<cv::Mat> plates = RandomPlates(21, w, h, 5);
  // Plates the statistics skip, each with its warning: empty, grey, of another size.
  plates.insert(plates.begin() + 3, cv::Mat());
  plates.insert(plates.begin() + 7, cv::Mat(h, w, CV_8UC1, cv::Scalar(9)));
  plates.push_back(cv::Mat(h + 1, w, CV_8UC3, cv::Scalar(1, 2, 3)));

  CleanPlateAccumulator acc("cam07", w, h);
  for (const cv::Mat& p : plates) acc.Add(p);
  const CleanPlateStats a = acc.Finish();
  const CleanPlateStats b = ComputeCleanPlateStats("cam07", w, h, plates);
  ASSERT_EQ(a.frames, 21);
  EXPECT_EQ(b.frames, a.frames);
  ExpectSameMat(b.mean, a.mean);
  ExpectSameMat(b.stddev, a.stddev);
  EXPECT_EQ(b.warnings, a.warnings);
  ASSERT_EQ(b.warnings.size(), 3u);
  EXPECT_EQ(b.warnings[0], "camera cam07, clean-plate frame 3: missing or unreadable; skipped");
  EXPECT_EQ(b.warnings[1], "camera cam07, clean-plate frame 7: not an 8-bit colour image; skipped");
  EXPECT_EQ(b.warnings[2], "camera cam07, clean-plate frame 23: is 37x24, the camera is 37x23; skipped");

  // Against the definition, in double precision, at every pixel and channel.
  double worst_mean = 0, worst_sd = 0;
  for (int y = 0; y < h; ++y)
    for (int i = 0; i < w * 3; ++i) {
      double s = 0, q = 0, n = 0;
      for (const cv::Mat& p : plates) {
        if (p.empty() || p.type() != CV_8UC3 || p.rows != h) continue;
        const double v = p.ptr<std::uint8_t>(y)[i];
        s += v, q += v * v, ++n;
      }
      const double mean = s / n, sd = std::sqrt(std::max(0.0, q / n - mean * mean));
      worst_mean = std::max(worst_mean, std::abs(b.mean.ptr<float>(y)[i] - mean));
      worst_sd = std::max(worst_sd, std::abs(b.stddev.ptr<float>(y)[i] - sd));
    }
  EXPECT_LT(worst_mean, 1e-4);
  EXPECT_LT(worst_sd, 1e-4);
}

TEST(CleanPlateStats, NoUsablePlateIsEmptyWithTheWarnings) {
  const CleanPlateStats s = ComputeCleanPlateStats("cam00", 8, 6, {cv::Mat(), cv::Mat(6, 8, CV_8UC3)(cv::Rect(0, 0, 4, 6))});
  EXPECT_TRUE(s.empty());
  EXPECT_TRUE(s.mean.empty());
  ASSERT_EQ(s.warnings.size(), 2u);
  EXPECT_NE(s.warnings[1].find("is 4x6, the camera is 8x6"), std::string::npos);
}

// The keyer's sigma as OpenCV's operations compute it one after another: the reference the one-pass
// computation must equal exactly (a model built from either keys the same pixels).
cv::Mat SigmaByOpenCv(const CleanPlateStats& stats, const StatisticalOptions& o) {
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

TEST(CleanPlateStats, EffectiveSigmaEqualsOpenCvsOperationsExactly) {
  const CleanPlateStats stats = ComputeCleanPlateStats("cam01", 64, 48, RandomPlates(20, 64, 48, 11));
  int compared = 0;
  for (int radius : {0, 1, 3})
    for (double gain : {1.0, 1.37, 2.5})
      for (double floor : {0.0, 1.2, 4.0}) {
        StatisticalOptions o;
        o.sigma_pool_radius = radius;
        o.noise_gain = gain;
        o.sigma_floor = floor;
        const cv::Mat ours = EffectiveSigma(stats, o);
        const cv::Mat ref = SigmaByOpenCv(stats, o);
        ASSERT_EQ(ours.type(), CV_32FC3);
        ASSERT_EQ(ours.size(), ref.size());
        EXPECT_EQ(std::memcmp(ours.data, ref.data, ref.total() * ref.elemSize()), 0)
            << "radius " << radius << ", gain " << gain << ", floor " << floor;
        ++compared;
      }
  EXPECT_EQ(compared, 27);
  EXPECT_TRUE(EffectiveSigma(CleanPlateStats(), StatisticalOptions()).empty());
}

}  // namespace
}  // namespace hullcap::keying
