// Test helper: the board rendered through a rig and detected, in memory (no session files), and the
// board's spec in both modules' types.
#pragma once

#include "rigs/calibration/board_observations.h"
#include "rigs/calibration/calibration_board.h"
#include "rigs/calibration/rig_calibration.h"
#include "sim/boards/board_placements.h"
#include "sim/boards/board_renderer.h"

#include <tbb/parallel_for.h>

#include <vector>

namespace hullcap::testing {

inline CalibrationBoard ToCalibrationBoard(const sim::CharucoBoardSpec& s) {
  CalibrationBoard b;
  b.dictionary = s.dictionary;
  b.squares_x = s.squares_x;
  b.squares_y = s.squares_y;
  b.square_length = s.square_length;
  b.marker_length = s.marker_length;
  return b;
}

// Placement 0 defines the world; the other boards lying on the floor pin its plane.
inline FloorFrames FloorFramesOf(const std::vector<sim::BoardPlacement>& placements) {
  FloorFrames floor(0);
  for (std::size_t f = 1; f < placements.size(); ++f)
    if (placements[f].on_floor) floor.others.push_back(int(f));
  return floor;
}

inline BoardObservations RenderAndDetect(const Rig& rig, const sim::CharucoBoardSpec& spec,
                                         const std::vector<sim::BoardPlacement>& placements,
                                         const sim::BoardRenderOptions& render, std::uint64_t seed) {
  const sim::BoardRenderer renderer(spec, render);
  const BoardDetector detector(ToCalibrationBoard(spec));
  BoardObservations obs;
  obs.views.assign(rig.cameras.size(), std::vector<BoardDetection>(placements.size()));
  tbb::parallel_for(0, rig.CameraCount(), [&](int c) {
    const cv::Mat backdrop = sim::PlainBackdrop(rig.cameras[c]);
    for (std::size_t f = 0; f < placements.size(); ++f) {
      sim::BoardRenderStats stats;
      const cv::Mat image =
          renderer.Render(rig.cameras[c], placements[f].world_from_board, backdrop, seed * 7919 + f * 131 + c, &stats);
      if (stats.pixels_on_board > 0) obs.views[c][f] = detector.Detect(image);
    }
  });
  return obs;
}

}  // namespace hullcap::testing
