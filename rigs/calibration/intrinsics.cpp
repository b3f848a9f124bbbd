#include "rigs/calibration/intrinsics.h"

#include "common/input_error.h"

#include <opencv2/aruco/charuco.hpp>
#include <opencv2/calib3d.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace hullcap {

std::string IntrinsicsOptions::Check() const {
  if (min_views < 2) return "min_views must be at least 2";
  if (!(reject_factor > 1)) return "reject_factor must exceed 1";
  if (!(reject_floor_px >= 0)) return "reject_floor_px must not be negative";
  if (!(max_view_angle_deg > 0 && max_view_angle_deg <= 90)) return "max_view_angle_deg must be in (0, 90]";
  if (max_rounds < 1) return "max_rounds must be at least 1";
  return {};
}

double ViewAngleDeg(const CalibrationBoard& board, const Eigen::Vector3d& rvec, const Eigen::Vector3d& tvec) {
  const double angle = rvec.norm();
  const Eigen::Matrix3d R =
      angle > 0 ? Eigen::AngleAxisd(angle, rvec / angle).toRotationMatrix() : Eigen::Matrix3d::Identity();
  const Eigen::Vector3d centre = R * board.Centre() + tvec;
  const double c = std::abs(R.col(2).dot(centre.normalized()));
  return std::acos(std::min(1.0, c)) * 180.0 / 3.14159265358979323846;
}

IntrinsicsResult CalibrateIntrinsics(const CalibrationBoard& board, const std::vector<IntrinsicsView>& views,
                                     int width, int height, const IntrinsicsOptions& options) {
  if (const std::string err = options.Check(); !err.empty()) throw InputError("intrinsics options: " + err);
  IntrinsicsResult result;
  auto cv_board = cv::aruco::CharucoBoard::create(board.squares_x, board.squares_y, float(board.square_length),
                                                  float(board.marker_length),
                                                  cv::aruco::getPredefinedDictionary(CalibrationBoardDictionaryId(board)));
  std::vector<int> active;
  for (std::size_t i = 0; i < views.size(); ++i)
    if (views[i].detection && views[i].detection->size() >= 4) active.push_back(int(i));
  const int flags = options.fix_k3 ? cv::CALIB_FIX_K3 : 0;
  cv::Mat K, dist;
  for (int round = 0; round < options.max_rounds; ++round) {
    if (int(active.size()) < options.min_views) {
      std::ostringstream ss;
      ss << "only " << active.size() << " usable views of the board (at least " << options.min_views << " needed)";
      result.message = ss.str();
      result.ok = false;
      return result;
    }
    std::vector<std::vector<cv::Point2f>> corners;
    std::vector<std::vector<int>> ids;
    for (int i : active) {
      const BoardDetection& d = *views[i].detection;
      std::vector<cv::Point2f> pts;
      for (const Eigen::Vector2d& p : d.corners) pts.emplace_back(float(p.x()), float(p.y()));
      corners.push_back(pts);
      ids.push_back(d.ids);
    }
    std::vector<cv::Mat> rvecs, tvecs;
    cv::Mat std_in, std_ex, per_view;
    K = cv::Mat();
    dist = cv::Mat();
    const double rms = cv::aruco::calibrateCameraCharuco(
        corners, ids, cv_board, cv::Size(width, height), K, dist, rvecs, tvecs, std_in, std_ex, per_view, flags,
        cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-9));
    result.rms_px = rms;
    // Reject oblique views and views far worse than the median.
    std::vector<double> errs(active.size());
    for (std::size_t i = 0; i < active.size(); ++i) errs[i] = per_view.at<double>(int(i));
    std::vector<double> sorted = errs;
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    const double limit = std::max(options.reject_factor * sorted[sorted.size() / 2], options.reject_floor_px);
    std::vector<int> keep;
    for (std::size_t i = 0; i < active.size(); ++i) {
      const Eigen::Vector3d r(rvecs[i].at<double>(0), rvecs[i].at<double>(1), rvecs[i].at<double>(2));
      const Eigen::Vector3d t(tvecs[i].at<double>(0), tvecs[i].at<double>(1), tvecs[i].at<double>(2));
      const bool oblique = ViewAngleDeg(board, r, t) > options.max_view_angle_deg;
      if (errs[i] > limit || oblique) result.rejected_frames.push_back(views[active[i]].frame);
      else keep.push_back(active[i]);
    }
    if (keep.size() == active.size()) break;
    active = keep;
    if (round + 1 == options.max_rounds) {
      // The last round rejected views: recalibrate once more on what is left (if enough).
      if (int(active.size()) >= options.min_views) {
        corners.clear();
        ids.clear();
        for (int i : active) {
          std::vector<cv::Point2f> pts;
          for (const Eigen::Vector2d& p : views[i].detection->corners) pts.emplace_back(float(p.x()), float(p.y()));
          corners.push_back(pts);
          ids.push_back(views[i].detection->ids);
        }
        K = cv::Mat();
        dist = cv::Mat();
        result.rms_px = cv::aruco::calibrateCameraCharuco(corners, ids, cv_board, cv::Size(width, height), K, dist,
                                                          cv::noArray(), cv::noArray(), flags);
      }
    }
  }
  if (int(active.size()) < options.min_views) {
    result.message = "too few views left after rejecting outliers";
    return result;
  }
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) result.K(r, c) = K.at<double>(r, c);
  for (int i = 0; i < 5 && i < int(dist.total()); ++i) result.dist[i] = dist.at<double>(i);
  for (int i : active) result.used_frames.push_back(views[i].frame);
  std::sort(result.rejected_frames.begin(), result.rejected_frames.end());
  result.ok = true;
  if (!result.rejected_frames.empty())
    result.message = std::to_string(result.rejected_frames.size()) + " view(s) rejected (outlier or too oblique)";
  return result;
}

}  // namespace hullcap
