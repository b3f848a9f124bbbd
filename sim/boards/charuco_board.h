// A printed ChArUco calibration board as the simulated studio sees it: its layout (squares, markers,
// sizes in metres) and the printed image (OpenCV's own drawing) as a texture in board coordinates.
//
// Board frame (the one OpenCV 4.6 uses for CharucoBoard object points): origin at the outer top-left
// corner of the chessboard area, x along the squares_x direction, y along squares_y (down on the
// printed image), z = x × y pointing into the board, away from someone looking at the printed face.
// Inner corner `id` sits at ((id % (squares_x - 1) + 1) * square, (id / (squares_x - 1) + 1) * square, 0).
#pragma once

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include <string>

namespace hullcap::sim {

struct CharucoBoardSpec {
  std::string dictionary = "DICT_4X4_50";  // OpenCV predefined ArUco dictionary name
  int squares_x = 5;                        // chessboard squares along x
  int squares_y = 4;                        // chessboard squares along y
  double square_length = 0.25;              // metres
  double marker_length = 0.15;              // metres, < square_length
  double border = 0.06;                     // white paper around the chessboard area, metres

  std::string Check() const;  // empty when valid, else a sentence naming the field
  double Width() const { return squares_x * square_length; }   // chessboard area, metres
  double Height() const { return squares_y * square_length; }
  int CornerCount() const { return (squares_x - 1) * (squares_y - 1); }
  Eigen::Vector3d CornerPosition(int id) const;  // board frame, metres
  Eigen::Vector3d Centre() const { return {0.5 * Width(), 0.5 * Height(), 0.0}; }
  // {"type":"charuco","dictionary":...,"squares_x":...,...} (docs/formats.md, calibration session).
  std::string ToJson() const;
};

// The printed board: a grey-level image (255 paper, 0 ink) drawn by cv::aruco::CharucoBoard::draw at
// `pixels_per_square`, surrounded by the white border. Sample() is bilinear.
class BoardTexture {
 public:
  BoardTexture(const CharucoBoardSpec& spec, int pixels_per_square = 120);
  const CharucoBoardSpec& spec() const { return spec_; }
  const cv::Mat& image() const { return image_; }  // CV_8UC1, includes the border
  // True when (x, y) (board frame, metres) lies on the paper (chessboard area or border).
  bool OnPaper(double x, double y) const;
  // Reflectance in [0, 1] at board point (x, y), bilinear; paper white outside the chessboard area.
  float Sample(double x, double y) const;

 private:
  CharucoBoardSpec spec_;
  cv::Mat image_;
  double pixels_per_metre_ = 0;
  int border_px_ = 0;
};

}  // namespace hullcap::sim
