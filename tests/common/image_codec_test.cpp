// common/image_codec.h against OpenCV's imgcodecs, the reference it replaces: the same PNG bytes
// for the settings the product uses, JPEGs OpenCV decodes close to the source, and decoded pixels
// equal to OpenCV's decode of the same bytes.
#include "common/image_codec.h"

#include "common/input_error.h"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <string>
#include <vector>

namespace hullcap {
namespace {

// Random, flat and gradient images of `type` (CV_8UC1 or CV_8UC3), odd sizes included.
std::vector<cv::Mat> Images(int type) {
  std::vector<cv::Mat> out;
  cv::RNG rng(7);
  cv::Mat random(37, 53, type);
  rng.fill(random, cv::RNG::UNIFORM, 0, 256);
  out.push_back(random);
  out.push_back(cv::Mat(48, 64, type, cv::Scalar(90, 140, 200)));
  cv::Mat gradient(120, 161, type);
  for (int y = 0; y < gradient.rows; ++y)
    for (int x = 0; x < gradient.cols; ++x) {
      const cv::Scalar v((x * 255) / gradient.cols, (y * 255) / gradient.rows, ((x + y) * 3) % 256);
      if (type == CV_8UC1) gradient.at<std::uint8_t>(y, x) = std::uint8_t(v[0]);
      else gradient.at<cv::Vec3b>(y, x) = cv::Vec3b(std::uint8_t(v[0]), std::uint8_t(v[1]), std::uint8_t(v[2]));
    }
  out.push_back(gradient);
  // A region of a larger image: rows not contiguous.
  out.push_back(gradient(cv::Rect(3, 5, 100, 70)));
  return out;
}

std::vector<std::uint8_t> OpenCvEncode(const std::string& ext, const cv::Mat& img, const std::vector<int>& params) {
  std::vector<std::uint8_t> bytes;
  EXPECT_TRUE(cv::imencode(ext, img, bytes, params));
  return bytes;
}

bool Same(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0;
}

TEST(ImageCodec, PngBytesAreOpenCvsAtEveryLevelTheProductUses) {
  for (int type : {CV_8UC1, CV_8UC3})
    for (const cv::Mat& img : Images(type)) {
      for (int level : {1, 3, 9})
        EXPECT_EQ(EncodePng(img, level), OpenCvEncode(".png", img, {cv::IMWRITE_PNG_COMPRESSION, level}))
            << "type " << type << " " << img.cols << "x" << img.rows << " level " << level;
      EXPECT_EQ(EncodePng(img, -1), OpenCvEncode(".png", img, {})) << "without parameters, " << img.cols << "x" << img.rows;
    }
}

TEST(ImageCodec, PngOfFourChannelsAndSixteenBitsIsOpenCvsToo) {
  cv::Mat bgra(20, 30, CV_8UC4), deep(20, 30, CV_16UC1);
  cv::RNG rng(3);
  rng.fill(bgra, cv::RNG::UNIFORM, 0, 256);
  rng.fill(deep, cv::RNG::UNIFORM, 0, 65536);
  EXPECT_EQ(EncodePng(bgra, 3), OpenCvEncode(".png", bgra, {cv::IMWRITE_PNG_COMPRESSION, 3}));
  EXPECT_EQ(EncodePng(deep, 3), OpenCvEncode(".png", deep, {cv::IMWRITE_PNG_COMPRESSION, 3}));
}

TEST(ImageCodec, PngDecodesToOpenCvsPixelsInEveryMode) {
  cv::Mat bgra(20, 30, CV_8UC4), deep(17, 9, CV_16UC3);
  cv::RNG rng(5);
  rng.fill(bgra, cv::RNG::UNIFORM, 0, 256);
  rng.fill(deep, cv::RNG::UNIFORM, 0, 65536);
  std::vector<cv::Mat> sources = Images(CV_8UC1);
  for (const cv::Mat& m : Images(CV_8UC3)) sources.push_back(m);
  sources.push_back(bgra);
  sources.push_back(deep);
  for (const cv::Mat& src : sources) {
    const std::vector<std::uint8_t> bytes = OpenCvEncode(".png", src, {cv::IMWRITE_PNG_COMPRESSION, 3});
    for (int mode : {cv::IMREAD_UNCHANGED, cv::IMREAD_GRAYSCALE, cv::IMREAD_COLOR}) {
      std::string why;
      const cv::Mat ours = DecodeImage(bytes, mode, &why);
      ASSERT_FALSE(ours.empty()) << why;
      EXPECT_TRUE(Same(ours, cv::imdecode(bytes, mode))) << "type " << src.type() << " mode " << mode;
    }
  }
}

TEST(ImageCodec, JpegIsCloseToTheSourceAndDecodesAsOpenCvDecodesIt) {
  for (int type : {CV_8UC1, CV_8UC3})
    for (const cv::Mat& img : Images(type)) {
      if (img.cols < 100) continue;  // the gradients: a photograph-like source, not noise
      const std::vector<std::uint8_t> ours = EncodeJpeg(img, 85);
      const cv::Mat back = cv::imdecode(ours, cv::IMREAD_UNCHANGED);
      ASSERT_FALSE(back.empty());
      ASSERT_EQ(back.type(), img.type());
      cv::Mat diff;
      cv::absdiff(back, img, diff);
      EXPECT_LT(cv::mean(diff)[0], 3.0) << "type " << type;
      // The same settings as OpenCV's encoder: the same bytes.
      EXPECT_EQ(ours, OpenCvEncode(".jpg", img, {cv::IMWRITE_JPEG_QUALITY, 85})) << "type " << type;
      for (int mode : {cv::IMREAD_UNCHANGED, cv::IMREAD_GRAYSCALE, cv::IMREAD_COLOR})
        EXPECT_TRUE(Same(DecodeImage(ours, mode), cv::imdecode(ours, mode))) << "type " << type << " mode " << mode;
    }
}

TEST(ImageCodec, JpegSubsamplesChromaAsOpenCvDoes) {
  const std::vector<std::uint8_t> jpg = EncodeJpeg(Images(CV_8UC3)[2], 90);
  // SOF0: 3 components, luma sampled 2x2, both chroma 1x1 (4:2:0).
  std::size_t at = 2;
  while (at + 1 < jpg.size() && !(jpg[at] == 0xff && jpg[at + 1] == 0xc0)) ++at;
  ASSERT_LT(at + 18, jpg.size());
  EXPECT_EQ(jpg[at + 9], 3);
  EXPECT_EQ(jpg[at + 11], 0x22);
  EXPECT_EQ(jpg[at + 14], 0x11);
  EXPECT_EQ(jpg[at + 17], 0x11);
}

TEST(ImageCodec, DamagedBytesAreAnEmptyImageWithAReason) {
  const std::vector<std::uint8_t> png = EncodePng(Images(CV_8UC3)[0], 3);
  const std::vector<std::uint8_t> jpg = EncodeJpeg(Images(CV_8UC3)[2], 85);
  std::string why;
  EXPECT_TRUE(DecodeImage(std::vector<std::uint8_t>(png.begin(), png.begin() + std::ptrdiff_t(png.size() / 2)),
                          cv::IMREAD_COLOR, &why)
                  .empty());
  EXPECT_FALSE(why.empty());
  std::vector<std::uint8_t> flipped = png;
  flipped[png.size() / 2] ^= 0x5a;  // inside IDAT: the checksum no longer matches
  EXPECT_TRUE(DecodeImage(flipped, cv::IMREAD_COLOR, &why).empty());
  EXPECT_FALSE(why.empty());
  EXPECT_TRUE(DecodeImage(std::vector<std::uint8_t>(jpg.begin(), jpg.begin() + 100), cv::IMREAD_COLOR, &why).empty());
  EXPECT_FALSE(why.empty());
  EXPECT_TRUE(DecodeImage(std::vector<std::uint8_t>{'B', 'M', 0, 0}, cv::IMREAD_COLOR, &why).empty());
  EXPECT_NE(why.find("neither a PNG nor a JPEG"), std::string::npos) << why;
  // A header claiming 60000 x 60000: refused before anything is allocated.
  std::vector<std::uint8_t> huge = png;
  for (int at : {16, 20}) {
    huge[std::size_t(at)] = 0;
    huge[std::size_t(at) + 1] = 0;
    huge[std::size_t(at) + 2] = 0xea;
    huge[std::size_t(at) + 3] = 0x60;
  }
  EXPECT_TRUE(DecodeImage(huge, cv::IMREAD_COLOR, &why).empty());
  EXPECT_FALSE(why.empty());
}

TEST(ImageCodec, ImagesItCannotEncodeAreASentence) {
  EXPECT_THROW(EncodePng(cv::Mat(), 1), InputError);
  EXPECT_THROW(EncodePng(cv::Mat(4, 4, CV_32FC1, cv::Scalar(0)), 1), InputError);
  EXPECT_THROW(EncodePng(cv::Mat(4, 4, CV_8UC1, cv::Scalar(0)), 10), InputError);
  EXPECT_THROW(EncodeJpeg(cv::Mat(4, 4, CV_16UC3, cv::Scalar(0)), 90), InputError);
}

}  // namespace
}  // namespace hullcap
