#include "common/grey_png_encode.h"

#include "common/input_error.h"
#include "common/png_fast_decode.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <random>

namespace hullcap {
namespace {

cv::Mat Mask(unsigned seed) {
  cv::Mat m(97, 131, CV_8UC1, cv::Scalar(0));
  std::mt19937 rng(seed);
  for (int y = 0; y < m.rows; ++y)
    for (int x = 0; x < m.cols; ++x) m.at<std::uint8_t>(y, x) = (x - 60) * (x - 60) + (y - 50) * (y - 50) < 1600 ? 255 : 0;
  for (int k = 0; k < 50; ++k) m.at<std::uint8_t>(int(rng() % 97), int(rng() % 131)) = std::uint8_t(rng());
  return m;
}

TEST(GreyPngEncode, OpenCvReadsBackTheSamePixelsAtEveryLevel) {
  for (int level = 0; level <= 9; ++level) {
    const cv::Mat m = Mask(unsigned(level));
    const std::vector<std::uint8_t> png = EncodeGreyPng(m, level);
    const cv::Mat back = cv::imdecode(png, cv::IMREAD_UNCHANGED);
    ASSERT_EQ(back.type(), CV_8UC1) << "level " << level;
    ASSERT_EQ(back.size(), m.size());
    EXPECT_EQ(cv::norm(back, m, cv::NORM_INF), 0) << "level " << level;
    cv::Mat fast;  // and the fast reader takes it
    ASSERT_TRUE(DecodePngFast(png.data(), png.size(), cv::IMREAD_UNCHANGED, &fast));
    EXPECT_EQ(cv::norm(fast, m, cv::NORM_INF), 0);
  }
}

TEST(GreyPngEncode, HigherLevelsAreNoLarger) {
  const cv::Mat m = Mask(3);
  EXPECT_LT(EncodeGreyPng(m, 1).size(), EncodeGreyPng(m, 0).size());
  EXPECT_LE(EncodeGreyPng(m, 9).size(), EncodeGreyPng(m, 1).size());
}

// A silhouette's long runs: the run-length strategy of the fast levels packs them no larger than
// zlib's default strategy at the same level, and a high level smaller still.
TEST(GreyPngEncode, RunLengthLevelsPackASilhouetteTightly) {
  cv::Mat m(480, 640, CV_8UC1, cv::Scalar(0));
  for (int y = 100; y < 440; ++y)
    for (int x = 280 - y / 8; x < 360 + y / 10; ++x) m.at<std::uint8_t>(y, x) = 255;
  const std::size_t rle = EncodeGreyPng(m, 1).size();
  const cv::Mat back = cv::imdecode(EncodeGreyPng(m, 1), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(cv::norm(back, m, cv::NORM_INF), 0);
  std::vector<std::uint8_t> default_strategy;
  ASSERT_TRUE(cv::imencode(".png", m, default_strategy, {cv::IMWRITE_PNG_COMPRESSION, 1}));
  EXPECT_LT(rle, default_strategy.size());
  EXPECT_LT(rle, 4000u);  // 307 200 pixels
  EXPECT_LE(EncodeGreyPng(m, 9).size(), rle);
}

TEST(GreyPngEncode, RefusesWhatIsNotAGreyImage) {
  EXPECT_THROW(EncodeGreyPng(cv::Mat(), 1), InputError);
  EXPECT_THROW(EncodeGreyPng(cv::Mat(4, 4, CV_8UC3, cv::Scalar::all(0)), 1), InputError);
  EXPECT_THROW(EncodeGreyPng(cv::Mat(4, 4, CV_8UC1, cv::Scalar(0)), 10), InputError);
}

}  // namespace
}  // namespace hullcap
