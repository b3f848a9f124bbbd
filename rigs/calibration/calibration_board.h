// The calibration target as the calibration reads it from a session: a ChArUco board described in
// session.json ("calibration_board", docs/formats.md). Board frame: OpenCV 4.6's CharucoBoard frame —
// origin at the outer top-left corner of the chessboard area, x along squares_x, y along squares_y,
// z = x × y into the board (away from the printed face).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <string>

namespace hullcap {

struct CalibrationBoard {
  std::string dictionary = "DICT_4X4_50";  // OpenCV predefined ArUco dictionary
  int squares_x = 5;
  int squares_y = 4;
  double square_length = 0.25;  // metres
  double marker_length = 0.15;  // metres

  std::string Check() const;  // empty when valid, else a sentence naming the field
  int CornerCount() const { return (squares_x - 1) * (squares_y - 1); }
  // Inner chessboard corner `id` in the board frame (metres), as OpenCV numbers them.
  Eigen::Vector3d CornerPosition(int id) const;
  Eigen::Vector3d Centre() const { return {0.5 * squares_x * square_length, 0.5 * squares_y * square_length, 0}; }
};

// Reads the board from a JSON object's text ({"type":"charuco", "dictionary":..., ...}); throws
// InputError naming `source` and the field.
CalibrationBoard ParseCalibrationBoard(const std::string& json_text, const std::string& source);
std::string CalibrationBoardToJson(const CalibrationBoard& board);
// OpenCV's id of the board's dictionary (cv::aruco::PREDEFINED_DICTIONARY_NAME), or -1.
int CalibrationBoardDictionaryId(const CalibrationBoard& board);

// The world frame the board defines when it lies face up on the floor: origin at its chessboard
// centre, world X along board x, world Y along board -y, Z up (board z points down into the floor).
Eigen::Isometry3d FloorWorldFromBoard(const CalibrationBoard& board);

}  // namespace hullcap
