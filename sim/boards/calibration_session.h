// Writes a simulated calibration session: the ChArUco board at random poses in the volume and lying on
// the floor, filmed by every camera of a known rig, with the truth beside it (docs/formats.md).
//
//   <out>/session.json          kind "calibration"; "calibration_board" (the board) and "floor_frame"
//   <out>/rig.json              a nominal rig: the true one perturbed, without distortion, as a studio's
//                               out-of-date calibration would be (calibration uses only names and sizes)
//   <out>/frames/<cam>/<frame>.png   frame k = board placement k (frame 0 = floor board)
//   <out>/ground_truth/rig.json              the true rig
//   <out>/ground_truth/board_poses.csv       frame,on_floor,qw,qx,qy,qz,tx,ty,tz (world_from_board, metres)
#pragma once

#include "rigs/rig.h"
#include "sim/boards/board_placements.h"
#include "sim/boards/board_renderer.h"
#include "sim/boards/charuco_board.h"

#include <opencv2/core/mat.hpp>

#include <cstdint>
#include <functional>
#include <string>

namespace hullcap::sim {

struct CalibrationSessionOptions {
  std::string out_dir;                 // session folder to create
  Rig rig;                             // the true rig the board is filmed through
  CharucoBoardSpec board;
  BoardPlacementOptions placements;
  BoardRenderOptions render;
  std::uint64_t seed = 1;              // noise seed (placements use placements.seed)
  std::string image_format = "png";
  // Perturbation of the nominal rig.json (1 sigma): camera centre (metres), rotation (degrees), focal (fraction).
  double nominal_position_sigma = 0.05;
  double nominal_rotation_sigma_deg = 1.0;
  double nominal_focal_sigma = 0.03;
  // Optional background per camera (e.g. a studio clean plate); empty Mat or no function = plain backdrop.
  std::function<cv::Mat(int camera)> background;
  std::string Check() const;
};

struct CalibrationSessionResult {
  std::string session_dir;
  int frames = 0;
  int views_with_board = 0;  // (camera, frame) pairs where the printed face is in the image
  double seconds = 0;
  std::string Summary() const;
};

// progress(done, total) after each frame (all cameras of one board placement).
CalibrationSessionResult SimulateCalibrationSession(const CalibrationSessionOptions& options,
                                                    const std::function<void(int, int)>& progress = nullptr);

// The nominal rig written as rig.json: deterministic perturbation of `truth` (see the options).
Rig NominalRig(const Rig& truth, const CalibrationSessionOptions& options);

}  // namespace hullcap::sim
