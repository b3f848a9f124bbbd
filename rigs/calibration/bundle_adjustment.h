// Global bundle adjustment of a camera rig on board observations (Ceres): every camera's intrinsics
// (fx, fy, cx, cy), distortion (k1, k2, p1, p2, k3) and cam_from_world, and every board placement's
// world_from_board, minimising corner reprojection errors in pixels under a Huber loss. The floor
// board's pose is held fixed: it is the world frame (gauge: 6 degrees of freedom fixed by it, scale
// by the board's square length). Boards laid on the floor at other places keep z = 0 and the normal up.
#pragma once

#include "rigs/calibration/calibration_board.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace hullcap {

struct BundleAdjustmentOptions {
  double huber_px = 1.0;        // robust loss scale, pixels
  double outlier_px = 1.5;      // after the first solve, corners with a larger error are dropped and it re-solves
  int max_iterations = 200;
  bool fix_k3 = false;
  bool fix_intrinsics = false;  // refine only poses
  int threads = 0;              // 0 = hardware concurrency
  std::string Check() const;
};

struct BundleCamera {
  bool used = false;  // false: the camera takes no part (no pose)
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  std::array<double, 5> dist{0, 0, 0, 0, 0};
  Eigen::Isometry3d cam_from_world = Eigen::Isometry3d::Identity();
};

struct BundleObservation {
  int camera = 0;
  int frame = 0;
  int corner_id = 0;
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();  // pixels
};

struct BundleProblem {
  CalibrationBoard board;
  std::vector<BundleCamera> cameras;
  std::vector<std::optional<Eigen::Isometry3d>> world_from_board;  // per frame; empty = not used
  int fixed_frame = -1;                                            // the floor board defining the world
  // Further frames with the board lying on the floor: their pose is world_from_board =
  // Translation(x, y, 0) · RotZ(yaw) · world_from_fixed_board, only x, y, yaw free, so each pins the
  // floor plane (z = 0, normal up) without moving the origin.
  std::vector<int> floor_frames;
  Eigen::Isometry3d world_from_fixed_board = Eigen::Isometry3d::Identity();
  std::vector<BundleObservation> observations;                     // only of used cameras and frames
};

struct BundleAdjustmentResult {
  bool converged = false;
  int iterations = 0;
  double initial_rms_px = 0;
  double final_rms_px = 0;     // over inlier corners
  int outliers = 0;
  std::vector<bool> inlier;    // per observation
  std::vector<Eigen::Vector2d> residual_px;  // per observation (predicted - observed)
  std::vector<BundleCamera> cameras;
  std::vector<std::optional<Eigen::Isometry3d>> world_from_board;
  double seconds = 0;
  std::string summary;
};

BundleAdjustmentResult BundleAdjust(const BundleProblem& problem, const BundleAdjustmentOptions& options);

}  // namespace hullcap
