#include "capture/pixel_format.h"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <random>

namespace hullcap::capture {
namespace {

const PixelFormat kBayer[] = {PixelFormat::kBayerRG8, PixelFormat::kBayerGR8, PixelFormat::kBayerGB8,
                              PixelFormat::kBayerBG8};

TEST(PixelFormat, NamesAndCodesRoundTrip) {
  for (PixelFormat f : AllPixelFormats()) {
    PixelFormat back;
    ASSERT_TRUE(ParsePixelFormat(PixelFormatName(f), &back));
    EXPECT_EQ(back, f);
    ASSERT_TRUE(FromPfncCode(PfncCode(f), &back));
    EXPECT_EQ(back, f);
    EXPECT_EQ(FrameBytes(640, 480, f), std::size_t(640 * 480 * (f == PixelFormat::kRGB8 ? 3 : 1)));
  }
  PixelFormat f;
  EXPECT_FALSE(ParsePixelFormat("YUV422_8", &f));
  EXPECT_FALSE(ParsePixelFormat("bayerrg8", &f));
}

TEST(PixelFormat, SfncBayerPatternsNameTheFirstRow) {
  // SFNC: the name lists the first two pixels of the first row; the second row holds the others.
  const int R = 2, G = 1, B = 0;
  auto expect = [&](PixelFormat f, int a, int b, int c, int d) {
    EXPECT_EQ(BayerChannelAt(f, 0, 0), a) << PixelFormatName(f);
    EXPECT_EQ(BayerChannelAt(f, 1, 0), b) << PixelFormatName(f);
    EXPECT_EQ(BayerChannelAt(f, 0, 1), c) << PixelFormatName(f);
    EXPECT_EQ(BayerChannelAt(f, 1, 1), d) << PixelFormatName(f);
    EXPECT_EQ(BayerChannelAt(f, 6, 4), a);  // periodic
    EXPECT_EQ(BayerChannelAt(f, 3, 5), d);
  };
  expect(PixelFormat::kBayerRG8, R, G, G, B);
  expect(PixelFormat::kBayerGR8, G, R, B, G);
  expect(PixelFormat::kBayerGB8, G, B, R, G);
  expect(PixelFormat::kBayerBG8, B, G, G, R);
}

TEST(PixelFormat, DemosaicRecoversFlatColoursForEveryBayerPattern) {
  // A flat field of three distinct channel values survives mosaic + demosaic exactly; with the
  // wrong OpenCV code (SFNC and OpenCV name patterns differently) red and blue would swap.
  const cv::Vec3b colour(30, 140, 220);  // B, G, R
  const cv::Mat bgr(48, 64, CV_8UC3, cv::Scalar(colour[0], colour[1], colour[2]));
  for (PixelFormat f : kBayer) {
    std::vector<std::uint8_t> raw(FrameBytes(bgr.cols, bgr.rows, f));
    BgrToRaw(bgr, f, raw.data());
    for (Demosaic d : {Demosaic::kBilinear, Demosaic::kEdgeAware, Demosaic::kVng}) {
      cv::Mat back;
      RawToBgr(raw.data(), bgr.cols, bgr.rows, f, back, d);
      ASSERT_EQ(back.type(), CV_8UC3);
      for (int y = 4; y < bgr.rows - 4; ++y)
        for (int x = 4; x < bgr.cols - 4; ++x)
          ASSERT_EQ(back.at<cv::Vec3b>(y, x), colour)
              << PixelFormatName(f) << " " << DemosaicName(d) << " at " << x << "," << y;
    }
  }
}

TEST(PixelFormat, DemosaicOfAGradientIsCloseToTheScene) {
  cv::Mat bgr(60, 80, CV_8UC3);
  for (int y = 0; y < bgr.rows; ++y)
    for (int x = 0; x < bgr.cols; ++x) bgr.at<cv::Vec3b>(y, x) = cv::Vec3b(uchar(2 * x), uchar(3 * y), uchar(x + y));
  for (PixelFormat f : kBayer) {
    std::vector<std::uint8_t> raw(FrameBytes(bgr.cols, bgr.rows, f));
    BgrToRaw(bgr, f, raw.data());
    cv::Mat back;
    RawToBgr(raw.data(), bgr.cols, bgr.rows, f, back);
    const cv::Rect inner(2, 2, bgr.cols - 4, bgr.rows - 4);
    EXPECT_LE(cv::norm(back(inner), bgr(inner), cv::NORM_INF), 2.0) << PixelFormatName(f);
  }
}

TEST(PixelFormat, BilinearDemosaicKeepsEveryRecordedSample) {
  // The lossless path: Bayer -> BGR -> Bayer gives back the very same sensor data.
  std::mt19937 rng(5);
  const int w = 64, h = 40;
  for (PixelFormat f : kBayer) {
    std::vector<std::uint8_t> raw(FrameBytes(w, h, f)), again(raw.size());
    for (auto& v : raw) v = std::uint8_t(rng());
    cv::Mat bgr;
    RawToBgr(raw.data(), w, h, f, bgr);
    BgrToRaw(bgr, f, again.data());
    EXPECT_EQ(raw, again) << PixelFormatName(f);
  }
}

TEST(PixelFormat, Rgb8AndMono8AreExact) {
  std::mt19937 rng(7);
  cv::Mat bgr(30, 50, CV_8UC3);
  for (int y = 0; y < bgr.rows; ++y)
    for (int x = 0; x < bgr.cols; ++x) bgr.at<cv::Vec3b>(y, x) = cv::Vec3b(uchar(rng()), uchar(rng()), uchar(rng()));
  std::vector<std::uint8_t> rgb(FrameBytes(bgr.cols, bgr.rows, PixelFormat::kRGB8));
  BgrToRaw(bgr, PixelFormat::kRGB8, rgb.data());
  EXPECT_EQ(rgb[0], bgr.at<cv::Vec3b>(0, 0)[2]);  // R first on the wire
  EXPECT_EQ(rgb[2], bgr.at<cv::Vec3b>(0, 0)[0]);
  cv::Mat back;
  RawToBgr(rgb.data(), bgr.cols, bgr.rows, PixelFormat::kRGB8, back);
  EXPECT_EQ(cv::norm(back, bgr, cv::NORM_INF), 0.0);

  std::vector<std::uint8_t> mono(FrameBytes(bgr.cols, bgr.rows, PixelFormat::kMono8)), again(mono.size());
  for (auto& v : mono) v = std::uint8_t(rng());
  RawToBgr(mono.data(), bgr.cols, bgr.rows, PixelFormat::kMono8, back);
  const cv::Vec3b p = back.at<cv::Vec3b>(3, 4);
  EXPECT_EQ(p[0], mono[3 * bgr.cols + 4]);
  EXPECT_EQ(p[1], p[0]);
  EXPECT_EQ(p[2], p[0]);
  BgrToRaw(back, PixelFormat::kMono8, again.data());
  EXPECT_EQ(mono, again);
}

TEST(PixelFormat, RawToBgrReusesTheCallersImage) {
  std::vector<std::uint8_t> raw(FrameBytes(32, 16, PixelFormat::kBayerRG8), 100);
  cv::Mat bgr(16, 32, CV_8UC3);
  const uchar* before = bgr.data;
  RawToBgr(raw.data(), 32, 16, PixelFormat::kBayerRG8, bgr);
  EXPECT_EQ(bgr.data, before);  // no allocation per frame
}

}  // namespace
}  // namespace hullcap::capture
