#include "capture/keying/mask_metrics.h"

#include "common/input_error.h"

namespace hullcap::keying {

MaskComparison CompareMasks(const cv::Mat& mask, const cv::Mat& truth, const std::string& what) {
  if (mask.type() != CV_8UC1 || truth.type() != CV_8UC1)
    throw InputError(what + ": masks must be 8-bit single-channel images");
  if (mask.size() != truth.size())
    throw InputError(what + ": mask is " + std::to_string(mask.cols) + "x" + std::to_string(mask.rows) +
                     " but the reference is " + std::to_string(truth.cols) + "x" + std::to_string(truth.rows));
  MaskComparison c;
  for (int y = 0; y < mask.rows; ++y) {
    const std::uint8_t* m = mask.ptr<std::uint8_t>(y);
    const std::uint8_t* t = truth.ptr<std::uint8_t>(y);
    long long tp = 0, fp = 0, fn = 0;
    for (int x = 0; x < mask.cols; ++x) {
      const bool a = m[x] != 0, b = t[x] != 0;
      tp += a & b;
      fp += a & !b;
      fn += !a & b;
    }
    c.tp += tp, c.fp += fp, c.fn += fn;
    c.tn += mask.cols - tp - fp - fn;
  }
  return c;
}

}  // namespace hullcap::keying
