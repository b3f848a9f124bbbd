// Initial camera and board poses in one world frame: every view (a camera seeing the board in a frame)
// gives cam_from_board by solvePnP; cameras and board placements are the nodes of a graph whose edges are
// these views. A maximum spanning tree grown from the floor board (whose world pose is known) chains the
// poses: cam_from_world = cam_from_board · board_from_world, world_from_board = world_from_cam · cam_from_board.
// Cameras the tree cannot reach form separate groups — the rig falls apart.
#pragma once

#include "rigs/calibration/board_detection.h"
#include "rigs/calibration/calibration_board.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <optional>
#include <vector>

namespace hullcap {

struct ViewPose {
  int camera = 0;
  int frame = 0;                    // index into the observations (0-based)
  Eigen::Isometry3d cam_from_board = Eigen::Isometry3d::Identity();
  int corners = 0;
  double rms_px = 0;                // reprojection RMS of the PnP solution
  double view_angle_deg = 0;        // board normal vs line of sight
};

// solvePnP (IPPE for the planar board, then Levenberg-Marquardt refinement). False if it fails.
bool SolveViewPose(const CalibrationBoard& board, const BoardDetection& detection, const Eigen::Matrix3d& K,
                   const std::array<double, 5>& dist, ViewPose* pose);

struct PoseGraphResult {
  std::vector<std::optional<Eigen::Isometry3d>> cam_from_world;    // per camera; empty when unreachable
  std::vector<std::optional<Eigen::Isometry3d>> world_from_board;  // per frame; empty when unreachable
  // Connected groups of cameras (each sorted; groups ordered by size, largest first). With a connected
  // rig there is one group. Cameras without any view are groups of their own.
  std::vector<std::vector<int>> camera_groups;
  int floor_group = -1;  // index of the group that sees the floor board, -1 when no camera does
  bool Connected() const { return camera_groups.size() == 1 && floor_group == 0; }
};

PoseGraphResult InitialPoses(int camera_count, int frame_count, const std::vector<ViewPose>& views,
                             int floor_frame, const Eigen::Isometry3d& world_from_floor_board);

}  // namespace hullcap
