#include "rigs/calibration/board_detection.h"

#include "common/input_error.h"

#include <opencv2/aruco/charuco.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <numeric>

namespace hullcap {

std::string BoardDetectionOptions::Check() const {
  if (min_corners < 4) return "min_corners must be at least 4 (a pose needs four points)";
  if (!(min_marker_perimeter_rate > 0 && min_marker_perimeter_rate < 1))
    return "min_marker_perimeter_rate must be in (0, 1)";
  return {};
}

struct BoardDetector::Impl {
  cv::Ptr<cv::aruco::Dictionary> dictionary;
  cv::Ptr<cv::aruco::CharucoBoard> board;
  cv::Ptr<cv::aruco::DetectorParameters> params;
};

BoardDetector::BoardDetector(const CalibrationBoard& board, const BoardDetectionOptions& options)
    : board_(board), options_(options), impl_(std::make_unique<Impl>()) {
  if (const std::string err = board.Check(); !err.empty()) throw InputError("calibration board: " + err);
  if (const std::string err = options.Check(); !err.empty()) throw InputError("board detection options: " + err);
  impl_->dictionary = cv::aruco::getPredefinedDictionary(CalibrationBoardDictionaryId(board));
  impl_->board = cv::aruco::CharucoBoard::create(board.squares_x, board.squares_y, float(board.square_length),
                                                 float(board.marker_length), impl_->dictionary);
  impl_->params = cv::aruco::DetectorParameters::create();
  impl_->params->minMarkerPerimeterRate = options.min_marker_perimeter_rate;
  // Sub-pixel refinement happens on the chessboard corners; marker corners only seed them.
  impl_->params->cornerRefinementMethod = cv::aruco::CORNER_REFINE_NONE;
}

namespace {
// interpolateCornersCharuco (OpenCV 4.6) returns corners offset by about +0.5 px in x and y against the
// pixel-centre convention (measured on exactly rendered boards: tests/calibration/board_render_test).
// Refining again with cornerSubPix and a window that stays inside the four squares around each corner
// (clear of the markers) removes the offset.
void RefineCorners(const cv::Mat& grey, const CalibrationBoard& board, const std::vector<int>& ids,
                   std::vector<cv::Point2f>* corners) {
  const int per_row = board.squares_x - 1;
  // Local square size in pixels: distance to a detected neighbour along a row or a column.
  std::vector<float> square_px(ids.size(), 0.0f);
  for (std::size_t i = 0; i < ids.size(); ++i) {
    float best = 0;
    for (std::size_t j = 0; j < ids.size(); ++j) {
      const int dx = std::abs(ids[i] % per_row - ids[j] % per_row), dy = std::abs(ids[i] / per_row - ids[j] / per_row);
      if (dx + dy != 1) continue;
      const cv::Point2f d = (*corners)[i] - (*corners)[j];
      const float len = std::sqrt(d.dot(d));
      best = best == 0 ? len : std::min(best, len);
    }
    square_px[i] = best;
  }
  const double clear = 0.5 * (board.square_length - board.marker_length) / board.square_length;  // fraction
  for (std::size_t i = 0; i < ids.size(); ++i) {
    // The window (half size w) must stay clear of the markers: w < clear * square, with a margin for
    // perspective; at least 2 px for a stable estimate (also for a corner without detected neighbours).
    const int w = std::max(2, std::min(8, int(std::floor(0.8 * clear * square_px[i]))));
    std::vector<cv::Point2f> one{(*corners)[i]};
    cv::cornerSubPix(grey, one, cv::Size(w, w), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 50, 0.001));
    const cv::Point2f moved = one[0] - (*corners)[i];
    if (moved.dot(moved) < 4.0f) (*corners)[i] = one[0];
  }
}
}  // namespace

BoardDetector::~BoardDetector() = default;
BoardDetector::BoardDetector(BoardDetector&&) noexcept = default;

BoardDetection BoardDetector::Detect(const cv::Mat& image) const {
  BoardDetection out;
  if (image.empty()) return out;
  cv::Mat grey;
  if (image.channels() == 3) cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  else grey = image;
  std::vector<int> marker_ids;
  std::vector<std::vector<cv::Point2f>> marker_corners, rejected;
  cv::aruco::detectMarkers(grey, impl_->dictionary, marker_corners, marker_ids, impl_->params, rejected);
  if (options_.refine_markers && !marker_ids.empty())
    cv::aruco::refineDetectedMarkers(grey, impl_->board, marker_corners, marker_ids, rejected);
  out.markers = int(marker_ids.size());
  if (marker_ids.empty()) return out;
  std::vector<cv::Point2f> corners;
  std::vector<int> ids;
  // Without camera parameters the corners are found by local homographies, then cornerSubPix.
  cv::aruco::interpolateCornersCharuco(marker_corners, marker_ids, grey, impl_->board, corners, ids,
                                       cv::noArray(), cv::noArray(), 2);
  if (int(ids.size()) < options_.min_corners) return out;
  RefineCorners(grey, board_, ids, &corners);
  std::vector<int> order(ids.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return ids[a] < ids[b]; });
  for (int i : order) {
    out.ids.push_back(ids[i]);
    out.corners.emplace_back(corners[i].x, corners[i].y);
  }
  return out;
}

}  // namespace hullcap
