// The board as every camera saw it in a calibration session: one detection per camera and frame.
#pragma once

#include "rigs/calibration/board_detection.h"
#include "session/session.h"

#include <functional>
#include <string>
#include <vector>

namespace hullcap {

struct BoardObservations {
  int first_frame = 0;
  // views[camera][frame - first_frame]; an empty detection where the board was not found.
  std::vector<std::vector<BoardDetection>> views;
  std::vector<std::string> issues;  // frames that could not be read (flagged, skipped)

  int CameraCount() const { return int(views.size()); }
  int FrameCount() const { return views.empty() ? 0 : int(views[0].size()); }
  int ViewCount(int camera) const;    // frames where the camera found the board
  int CornerCount(int camera) const;  // corners over those frames
};

// Detects the board in every frame of every camera (parallel). progress(done, total) counts images.
BoardObservations DetectBoards(const Session& session, const CalibrationBoard& board,
                               const BoardDetectionOptions& options,
                               const std::function<void(int, int)>& progress = nullptr);

}  // namespace hullcap
