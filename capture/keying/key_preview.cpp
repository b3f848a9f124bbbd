#include "capture/keying/key_preview.h"

#include "capture/keying/key_frame.h"

#include <opencv2/imgproc.hpp>

namespace hullcap::keying {

cv::Mat MakeKeyPreview(const cv::Mat& image, const cv::Mat& mask, std::uint32_t flags, const std::string& label) {
  cv::Mat out;
  if (image.empty() || image.type() != CV_8UC3) {
    out = cv::Mat(480, 640, CV_8UC3, cv::Scalar(40, 40, 40));
  } else {
    out = image.clone();
  }
  if (!mask.empty() && mask.size() == out.size() && mask.type() == CV_8UC1) {
    cv::Mat dim = out * 0.35;
    dim.copyTo(out, mask == 0);
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(mask.clone(), contours, cv::RETR_LIST, cv::CHAIN_APPROX_SIMPLE);
    cv::drawContours(out, contours, -1, cv::Scalar(0, 255, 255), 1, cv::LINE_8);
  }
  const double scale = std::max(0.4, out.cols / 1600.0);
  cv::putText(out, label, {8, int(22 * scale / 0.4)}, cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(255, 255, 255), 1,
              cv::LINE_AA);
  if (flags & kUnusableFlags) {
    std::string text = "FLAGGED:";
    for (const std::string& n : FlagNames(flags & kUnusableFlags)) text += " " + n;
    cv::putText(out, text, {8, int(48 * scale / 0.4)}, cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(0, 0, 255), 1,
                cv::LINE_AA);
  }
  return out;
}

}  // namespace hullcap::keying
