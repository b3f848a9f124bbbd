// Encoding and decoding PNG and JPEG bytes in memory with libpng and libjpeg, the way OpenCV's
// imgcodecs does (the same library calls, so the same bytes and the same pixels) without linking
// imgcodecs, whose Debian build pulls in some 150 shared libraries (GDAL, GDCM, OpenEXR, ...) that
// every hullcap process would pay for at start-up.
#pragma once

#include <opencv2/core/mat.hpp>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace hullcap {

// How a decoded image is laid out; the values are cv::IMREAD_*'s, so either may be passed.
enum ImageDecodeMode : int {
  kDecodeUnchanged = -1,  // as stored: grey 1 channel, RGB 3 (BGR order), with alpha 4, 16 bits kept
  kDecodeGrey = 0,        // 8-bit, 1 channel (colour converted)
  kDecodeColour = 1,      // 8-bit, 3 channels BGR (grey replicated)
};

// PNG of an 8- or 16-bit, 1-, 3- (BGR) or 4-channel (BGRA) image. compression 0..9: as
// cv::imencode(".png", image, {cv::IMWRITE_PNG_COMPRESSION, compression}); -1: as cv::imencode
// without parameters (fastest level, run-length strategy, Sub filter). Throws InputError for an
// empty image or one of another depth or channel count.
std::vector<std::uint8_t> EncodePng(const cv::Mat& image, int compression);

// Baseline JPEG (4:2:0, as cv::imencode(".jpg", image, {cv::IMWRITE_JPEG_QUALITY, quality})) of an
// 8-bit grey, BGR or BGRA image (alpha dropped). quality 0..100 (clamped, as OpenCV does). Throws
// InputError for an empty image or one of another depth or channel count.
std::vector<std::uint8_t> EncodeJpeg(const cv::Mat& image, int quality);

// Decodes PNG or JPEG bytes (the format follows the first bytes). mode: ImageDecodeMode (or a
// cv::IMREAD_* value of the three). Returns an empty Mat when the bytes are neither format, are
// damaged or truncated, or state a size beyond 2^20 on a side or 2^30 pixels (OpenCV's limits);
// *why (if given) then says which, in a few words. A JPEG's EXIF orientation is not applied (cv::imread
// applies it; hullcap's JPEGs carry none). Throws std::bad_alloc when there is no memory for the image.
cv::Mat DecodeImage(const std::uint8_t* data, std::size_t size, int mode, std::string* why = nullptr);
inline cv::Mat DecodeImage(const std::vector<std::uint8_t>& bytes, int mode, std::string* why = nullptr) {
  return DecodeImage(bytes.data(), bytes.size(), mode, why);
}

}  // namespace hullcap
