// One camera's intrinsics (fx, fy, cx, cy and OpenCV's k1, k2, p1, p2, k3) from its views of the
// board (cv::aruco::calibrateCameraCharuco), with rejection of views that do not fit: a view whose
// RMS error is far above the others', or that sees the board too obliquely for precise corners.
#pragma once

#include "rigs/calibration/board_detection.h"
#include "rigs/calibration/calibration_board.h"

#include <Eigen/Core>

#include <array>
#include <string>
#include <vector>

namespace hullcap {

struct IntrinsicsOptions {
  int min_views = 4;                 // fewer usable views: no intrinsic calibration for this camera
  bool fix_k3 = false;               // keep k3 at 0 (lenses with mild distortion)
  double reject_factor = 3.0;        // a view is rejected when its RMS exceeds factor × the median view RMS ...
  double reject_floor_px = 0.5;      // ... and this many pixels
  double max_view_angle_deg = 65.0;  // views at a larger angle between board normal and line of sight are dropped
  int max_rounds = 3;                // calibrate / reject rounds
  std::string Check() const;
};

struct IntrinsicsView {
  int frame = 0;                   // frame index (for reports)
  const BoardDetection* detection = nullptr;
};

struct IntrinsicsResult {
  bool ok = false;
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  std::array<double, 5> dist{0, 0, 0, 0, 0};
  double rms_px = 0;                 // over the kept views
  std::vector<int> used_frames;      // kept views
  std::vector<int> rejected_frames;  // views rejected as outliers or too oblique
  std::string message;               // why not ok, or what was rejected
};

IntrinsicsResult CalibrateIntrinsics(const CalibrationBoard& board, const std::vector<IntrinsicsView>& views,
                                     int width, int height, const IntrinsicsOptions& options);

// Angle (degrees) between the board normal and the camera's line of sight to the board centre for a
// board pose cam_from_board given as OpenCV rvec/tvec.
double ViewAngleDeg(const CalibrationBoard& board, const Eigen::Vector3d& rvec, const Eigen::Vector3d& tvec);

}  // namespace hullcap
