#include "studio_app/live_window/camera_mosaic.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace hullcap::app {

std::string CameraMosaicOptions::Check() const {
  if (tile_width < 16 || tile_width > 1024)
    return "tile_width must be between 16 and 1024 pixels (got " + std::to_string(tile_width) + ").";
  if (columns < 0 || columns > 16)
    return "columns must be between 1 and 16, or 0 for a square grid (got " + std::to_string(columns) + ").";
  if (!(tint >= 0 && tint <= 1)) return "tint must be between 0 and 1 (got " + std::to_string(tint) + ").";
  return "";
}

cv::Mat ComposeCameraMosaic(const std::vector<cv::Mat>& images, const std::vector<cv::Mat>& masks,
                            const CameraMosaicOptions& o) {
  const int n = int(images.size());
  if (n == 0) return {};
  int aspect_w = 4, aspect_h = 3;  // of the first image, for every tile
  for (const cv::Mat& im : images)
    if (!im.empty()) {
      aspect_w = im.cols, aspect_h = im.rows;
      break;
    }
  const int tw = o.tile_width, th = std::max(1, tw * aspect_h / aspect_w);
  const int square = int(std::ceil(std::sqrt(double(n))));
  const int cols = std::min(o.columns > 0 ? o.columns : square, n), rows = (n + cols - 1) / cols;
  cv::Mat out(rows * th, cols * tw, CV_8UC3, cv::Scalar(24, 24, 24));
  cv::Mat tile, mask, tinted;
  for (int c = 0; c < n; ++c) {
    cv::Mat dst = out(cv::Rect((c % cols) * tw, (c / cols) * th, tw, th));
    if (images[std::size_t(c)].empty() || images[std::size_t(c)].type() != CV_8UC3) continue;
    cv::resize(images[std::size_t(c)], tile, cv::Size(tw, th), 0, 0, cv::INTER_LINEAR);  // cheap; a preview
    if (std::size_t(c) < masks.size() && !masks[std::size_t(c)].empty()) {
      cv::resize(masks[std::size_t(c)], mask, cv::Size(tw, th), 0, 0, cv::INTER_NEAREST);
      cv::addWeighted(tile, 1.0 - o.tint, cv::Mat(tile.size(), CV_8UC3, kSilhouetteTintBgr), o.tint, 0.0, tinted);
      tinted.copyTo(tile, mask > 127);
    }
    tile.copyTo(dst);
  }
  // Thin separators between the tiles.
  for (int x = 1; x < cols; ++x) cv::line(out, {x * tw, 0}, {x * tw, out.rows - 1}, cv::Scalar(60, 60, 60));
  for (int y = 1; y < rows; ++y) cv::line(out, {0, y * th}, {out.cols - 1, y * th}, cv::Scalar(60, 60, 60));
  return out;
}

}  // namespace hullcap::app
