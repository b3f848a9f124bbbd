// Finds the ChArUco board's inner corners in an image: ArUco markers (cv::aruco::detectMarkers, with
// refineDetectedMarkers), then the chessboard corners between them (interpolateCornersCharuco, which
// refines them to sub-pixel precision).
#pragma once

#include "rigs/calibration/calibration_board.h"

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include <memory>
#include <string>
#include <vector>

namespace hullcap {

struct BoardDetectionOptions {
  int min_corners = 6;                     // fewer corners than this: the view is not used
  double min_marker_perimeter_rate = 0.02; // smallest marker perimeter, fraction of the larger image side
  bool refine_markers = true;              // recover missed markers from the board layout
  std::string Check() const;
};

struct BoardDetection {
  std::vector<int> ids;                  // corner ids, ascending
  std::vector<Eigen::Vector2d> corners;  // pixels, same order
  int markers = 0;                       // ArUco markers found
  int size() const { return int(ids.size()); }
};

class BoardDetector {
 public:
  BoardDetector(const CalibrationBoard& board, const BoardDetectionOptions& options = {});
  ~BoardDetector();
  BoardDetector(BoardDetector&&) noexcept;
  // Detects in a BGR or grey image. Fewer than min_corners corners gives an empty detection (markers kept).
  BoardDetection Detect(const cv::Mat& image) const;
  const CalibrationBoard& board() const { return board_; }

 private:
  struct Impl;
  CalibrationBoard board_;
  BoardDetectionOptions options_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hullcap
