#include "sim/boards/charuco_board.h"

#include "rigs/aruco_dictionary.h"
#include "common/input_error.h"

#include <nlohmann/json.hpp>
#include <opencv2/aruco/charuco.hpp>

#include <cmath>

namespace hullcap::sim {

std::string CharucoBoardSpec::Check() const {
  const int dict = ArucoDictionaryId(dictionary);
  if (dict < 0) return "dictionary '" + dictionary + "' is not an OpenCV predefined ArUco dictionary";
  if (squares_x < 2 || squares_y < 2) return "squares_x and squares_y must be at least 2";
  if (!(square_length > 0)) return "square_length must be positive (metres)";
  if (!(marker_length > 0 && marker_length < square_length))
    return "marker_length must be positive and smaller than square_length";
  if (!(border >= 0)) return "border must not be negative (metres)";
  const int markers = (squares_x * squares_y) / 2;
  const int dict_size = cv::aruco::getPredefinedDictionary(dict)->bytesList.rows;
  if (markers > dict_size)
    return "the board needs " + std::to_string(markers) + " markers but dictionary " + dictionary + " has " +
           std::to_string(dict_size);
  return {};
}

Eigen::Vector3d CharucoBoardSpec::CornerPosition(int id) const {
  const int per_row = squares_x - 1;
  return {(id % per_row + 1) * square_length, (id / per_row + 1) * square_length, 0.0};
}

std::string CharucoBoardSpec::ToJson() const {
  nlohmann::ordered_json j;
  j["type"] = "charuco";
  j["dictionary"] = dictionary;
  j["squares_x"] = squares_x;
  j["squares_y"] = squares_y;
  j["square_length"] = square_length;
  j["marker_length"] = marker_length;
  j["border"] = border;
  return j.dump();
}

BoardTexture::BoardTexture(const CharucoBoardSpec& spec, int pixels_per_square) : spec_(spec) {
  if (const std::string err = spec.Check(); !err.empty()) throw InputError("ChArUco board: " + err);
  if (pixels_per_square < 8) throw InputError("ChArUco board texture: pixels_per_square must be at least 8");
  auto dict = cv::aruco::getPredefinedDictionary(ArucoDictionaryId(spec.dictionary));
  auto board = cv::aruco::CharucoBoard::create(spec.squares_x, spec.squares_y, float(spec.square_length),
                                               float(spec.marker_length), dict);
  // OpenCV draws the squares on exact multiples of pixels_per_square, so pixel i of the chessboard
  // area covers board x in [i, i + 1) / pixels_per_metre: its centre is at (i + 0.5) / pixels_per_metre.
  cv::Mat chess;
  board->draw(cv::Size(spec.squares_x * pixels_per_square, spec.squares_y * pixels_per_square), chess, 0, 1);
  pixels_per_metre_ = pixels_per_square / spec.square_length;
  border_px_ = int(std::lround(spec.border * pixels_per_metre_));
  cv::copyMakeBorder(chess, image_, border_px_, border_px_, border_px_, border_px_, cv::BORDER_CONSTANT,
                     cv::Scalar(255));
}

bool BoardTexture::OnPaper(double x, double y) const {
  return x >= -spec_.border && y >= -spec_.border && x <= spec_.Width() + spec_.border &&
         y <= spec_.Height() + spec_.border;
}

float BoardTexture::Sample(double x, double y) const {
  // Texel centres at (i + 0.5) / pixels_per_metre in the chessboard area, shifted by the border.
  const double fx = x * pixels_per_metre_ + border_px_ - 0.5;
  const double fy = y * pixels_per_metre_ + border_px_ - 0.5;
  const int x0 = int(std::floor(fx)), y0 = int(std::floor(fy));
  const double ax = fx - x0, ay = fy - y0;
  auto at = [&](int xi, int yi) -> float {
    if (xi < 0 || yi < 0 || xi >= image_.cols || yi >= image_.rows) return 255.0f;
    return image_.at<unsigned char>(yi, xi);
  };
  const double v = (1 - ay) * ((1 - ax) * at(x0, y0) + ax * at(x0 + 1, y0)) +
                   ay * ((1 - ax) * at(x0, y0 + 1) + ax * at(x0 + 1, y0 + 1));
  return float(v / 255.0);
}

}  // namespace hullcap::sim
