// Agreement of a silhouette with a reference (the simulator's true silhouette): pixel counts,
// intersection over union, precision and recall. Counts add up over frames and cameras.
#pragma once

#include <opencv2/core/mat.hpp>

#include <string>

namespace hullcap::keying {

struct MaskComparison {
  long long tp = 0, fp = 0, fn = 0, tn = 0;  // pixels; positive = foreground
  double iou() const { return tp + fp + fn ? double(tp) / double(tp + fp + fn) : 1.0; }
  double precision() const { return tp + fp ? double(tp) / double(tp + fp) : 1.0; }
  double recall() const { return tp + fn ? double(tp) / double(tp + fn) : 1.0; }
  MaskComparison& operator+=(const MaskComparison& o) {
    tp += o.tp, fp += o.fp, fn += o.fn, tn += o.tn;
    return *this;
  }
};

// Both CV_8UC1 of one size, nonzero = foreground. Throws InputError naming `what` otherwise.
MaskComparison CompareMasks(const cv::Mat& mask, const cv::Mat& truth, const std::string& what = "silhouette");

}  // namespace hullcap::keying
