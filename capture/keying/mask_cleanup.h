// Clean-up of a raw keying mask: optional morphology, then connected components on run-length
// encoded rows (union-find over runs, so the cost follows the number of runs rather than pixels):
// small foreground components are dropped, small enclosed background holes are filled. Pixels
// outside the image count as background, so a hole touching the image border is not a hole.
#pragma once

#include "capture/keying/keyer_options.h"

#include <opencv2/core/mat.hpp>

#include <cstdint>
#include <vector>

namespace hullcap::keying {

struct CleanupStats {
  long raw_foreground_pixels = 0;  // before the clean-up
  int components_found = 0;    // 8-connected foreground components before the clean-up
  int components_kept = 0;
  int holes_filled = 0;        // 4-connected enclosed background components filled
  long pixels_removed = 0;     // foreground pixels dropped with small components
  long pixels_filled = 0;      // background pixels filled as holes
  long foreground_pixels = 0;  // after the clean-up
  int largest_component = 0;   // pixels
  bool touches_border = false;  // a kept component reaches the image border (performer cut off)
};

// Reusable buffers (one per thread) so that keying a frame allocates nothing in the steady state.
struct CleanupScratch {
  struct Run {
    int x0, x1;  // inclusive
    int y;
  };
  std::vector<Run> runs, bg_runs;
  std::vector<int> row_start, bg_row_start;
  std::vector<int> parent;
  std::vector<long> area;
  std::vector<std::uint8_t> flag;
  cv::Mat morph;
};

// `raw`: CV_8UC1, nonzero = foreground. Writes a 0/255 mask into *out (may be the same Mat as raw).
CleanupStats CleanupMask(const cv::Mat& raw, const CleanupOptions& options, cv::Mat* out,
                         CleanupScratch* scratch = nullptr);

// Trimap of a binary mask: 255 inside, 0 outside, 128 within `radius` pixels of the outline.
cv::Mat MakeTrimap(const cv::Mat& mask, int radius);

}  // namespace hullcap::keying
