// Reading a camera image or silhouette from a file without trusting its header: the size a PNG or
// JPEG header claims is checked against the size expected (the rig camera's) before anything is
// decoded, so a damaged or hostile file (a header claiming 60000 x 60000) is a flagged frame, not
// gigabytes of memory or a decoder's assertion; a decoder's exception is a sentence too.
#pragma once

#include <opencv2/core/mat.hpp>

#include <string>

namespace hullcap {

enum class ImageReadStatus { kOk, kMissing, kUnreadable, kWrongSize };

struct ImageRead {
  ImageReadStatus status = ImageReadStatus::kMissing;
  cv::Mat image;      // empty unless kOk
  std::string why;    // a sentence (without the path) unless kOk
  bool ok() const { return status == ImageReadStatus::kOk; }
};

// The width and height a PNG or JPEG file's header states; false when the file is neither, is
// too short to say, or cannot be opened.
bool ImageHeaderSize(const std::string& path, int* width, int* height);

// flags: an ImageDecodeMode (common/image_codec.h; cv::IMREAD_COLOR, _GRAYSCALE and _UNCHANGED have
// the same values). expected_width/height: the size the image must have (0 = any, then only what
// the decoder allows: 2^20 on a side, 2^30 pixels). PNG and JPEG files only.
ImageRead ReadImageFile(const std::string& path, int flags, int expected_width, int expected_height);

}  // namespace hullcap
