// Where the simulated operator holds the calibration board: random poses in the capture volume with
// the printed face turned towards a random direction (so different groups of cameras see it), and
// the board lying face up on the floor, which defines the world frame.
#pragma once

#include "rigs/rig.h"
#include "sim/boards/charuco_board.h"

#include <Eigen/Geometry>

#include <cstdint>
#include <string>
#include <vector>

namespace hullcap::sim {

struct BoardPlacementOptions {
  int held_count = 40;                 // boards held in the volume
  std::uint64_t seed = 1;
  double min_centre_height = 0.3;      // board centre height range, metres
  double max_centre_height = 2.2;
  double reach = 1.2;                  // the centre may leave the volume's sides by this much, metres
  double max_turn_deg = 35.0;          // the face points at a camera, turned away by up to this (±), degrees
  double min_elevation_deg = -30.0;    // face direction above the horizon (positive faces upwards)
  double max_elevation_deg = 60.0;
  double max_roll_deg = 180.0;         // in-plane rotation range (±), degrees
  double max_extra_tilt_deg = 25.0;    // random tilt about the board's own x and y axes (±), degrees
  bool floor_board = true;             // add the board lying on the floor as placement 0
  int extra_floor_boards = 4;          // then the board lying on the floor elsewhere (random x, y, turn)
  double floor_spread = 0.8;           // how far from the origin those lie (±, metres)
  std::string Check() const;
};

struct BoardPlacement {
  Eigen::Isometry3d world_from_board = Eigen::Isometry3d::Identity();
  bool on_floor = false;
};

// The pose of the board lying face up on the floor that defines the world frame: its chessboard
// centre at the world origin, board x along world X, board y along world -Y (so board z = world -Z:
// the printed face looks up). The calibration uses the same definition (docs/calibration.md).
Eigen::Isometry3d FloorBoardPose(const CharucoBoardSpec& spec);

// Placement 0 is the floor board (when enabled), then the extra floor boards, then `held_count` held boards. Deterministic in seed.
std::vector<BoardPlacement> MakeBoardPlacements(const Rig& rig, const CharucoBoardSpec& spec,
                                                const BoardPlacementOptions& options);

}  // namespace hullcap::sim
