#include "common/png_fast_decode.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <random>
#include <vector>

namespace hullcap {
namespace {

// Images whose rows make OpenCV's encoder pick every PNG filter: noise, gradients, flat areas, edges.
cv::Mat TestImage(int type, unsigned seed) {
  cv::Mat m(61, 83, type, cv::Scalar::all(0));
  std::mt19937 rng(seed);
  for (int y = 0; y < m.rows; ++y) {
    std::uint8_t* p = m.ptr<std::uint8_t>(y);
    for (int x = 0; x < m.cols * m.channels(); ++x) {
      if (y < 15) p[x] = std::uint8_t(rng());                      // noise
      else if (y < 30) p[x] = std::uint8_t(x * 3 + y * 2);        // gradient
      else if (y < 45) p[x] = (x / 7 + y / 5) % 2 ? 255 : 0;     // edges, as a mask has
      else p[x] = std::uint8_t((x * y) % 251 + (rng() % 3));     // smooth with a little noise
    }
  }
  return m;
}

std::vector<std::uint8_t> Encode(const cv::Mat& m, int level, int strategy) {
  std::vector<std::uint8_t> bytes;
  EXPECT_TRUE(cv::imencode(".png", m, bytes, {cv::IMWRITE_PNG_COMPRESSION, level, cv::IMWRITE_PNG_STRATEGY, strategy}));
  return bytes;
}

bool SamePixels(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0;
}

TEST(PngFastDecode, SamePixelsAsOpenCvForGreyAndColourAtEveryLevel) {
  for (int type : {CV_8UC1, CV_8UC3}) {
    for (int level : {0, 1, 6, 9}) {
      for (int strategy : {cv::IMWRITE_PNG_STRATEGY_DEFAULT, cv::IMWRITE_PNG_STRATEGY_FILTERED, cv::IMWRITE_PNG_STRATEGY_RLE}) {
        const std::vector<std::uint8_t> bytes = Encode(TestImage(type, unsigned(level * 7 + strategy)), level, strategy);
        for (int flags : {cv::IMREAD_COLOR, cv::IMREAD_UNCHANGED, cv::IMREAD_GRAYSCALE}) {
          const cv::Mat want = cv::imdecode(bytes, flags);
          cv::Mat got;
          const bool decoded = DecodePngFast(bytes.data(), bytes.size(), flags, &got);
          if (type == CV_8UC3 && flags == cv::IMREAD_GRAYSCALE) {
            EXPECT_FALSE(decoded) << "colour to grey is OpenCV's conversion";
            continue;
          }
          ASSERT_TRUE(decoded) << "type " << type << " level " << level << " strategy " << strategy << " flags " << flags;
          EXPECT_TRUE(SamePixels(got, want)) << "type " << type << " level " << level << " strategy " << strategy
                                             << " flags " << flags;
        }
      }
    }
  }
}

TEST(PngFastDecode, DeclinesDamagedFilesSoOpenCvReportsThem) {
  const std::vector<std::uint8_t> good = Encode(TestImage(CV_8UC3, 1), 1, cv::IMWRITE_PNG_STRATEGY_DEFAULT);
  cv::Mat out;
  // A flipped byte in the image data (the chunk's checksum no longer matches), a truncation, no signature.
  std::vector<std::uint8_t> bad = good;
  bad[bad.size() / 2] ^= 0x10;
  EXPECT_FALSE(DecodePngFast(bad.data(), bad.size(), cv::IMREAD_COLOR, &out));
  EXPECT_FALSE(DecodePngFast(good.data(), good.size() - 20, cv::IMREAD_COLOR, &out));
  bad = good;
  bad[1] = 'X';
  EXPECT_FALSE(DecodePngFast(bad.data(), bad.size(), cv::IMREAD_COLOR, &out));
  EXPECT_TRUE(out.empty());
}

TEST(PngFastDecode, DeclinesPngsItDoesNotHandle) {
  cv::Mat out;
  // 16-bit and RGBA images, and a JPEG: left to OpenCV.
  cv::Mat deep(10, 12, CV_16UC1, cv::Scalar(40000));
  std::vector<std::uint8_t> bytes;
  ASSERT_TRUE(cv::imencode(".png", deep, bytes));
  EXPECT_FALSE(DecodePngFast(bytes.data(), bytes.size(), cv::IMREAD_UNCHANGED, &out));
  cv::Mat rgba(10, 12, CV_8UC4, cv::Scalar(1, 2, 3, 4));
  ASSERT_TRUE(cv::imencode(".png", rgba, bytes));
  EXPECT_FALSE(DecodePngFast(bytes.data(), bytes.size(), cv::IMREAD_UNCHANGED, &out));
  ASSERT_TRUE(cv::imencode(".jpg", TestImage(CV_8UC3, 2), bytes));
  EXPECT_FALSE(DecodePngFast(bytes.data(), bytes.size(), cv::IMREAD_COLOR, &out));
  EXPECT_TRUE(out.empty());
}

}  // namespace
}  // namespace hullcap
