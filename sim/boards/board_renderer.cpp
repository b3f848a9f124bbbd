#include "sim/boards/board_renderer.h"

#include "common/input_error.h"

#include <opencv2/core.hpp>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

namespace hullcap::sim {

std::string BoardRenderOptions::Check() const {
  if (supersampling < 1 || supersampling > 8) return "supersampling must be in 1..8";
  if (!(noise_sigma >= 0)) return "noise_sigma must not be negative";
  if (!(paper_level > ink_level)) return "paper_level must exceed ink_level";
  if (!(shading >= 0 && shading < 1)) return "shading must be in [0, 1)";
  if (texture_pixels_per_square < 8) return "texture_pixels_per_square must be at least 8";
  return {};
}

BoardRenderer::BoardRenderer(const CharucoBoardSpec& spec, const BoardRenderOptions& options)
    : texture_(spec, options.texture_pixels_per_square), options_(options) {
  if (const std::string err = options.Check(); !err.empty()) throw InputError("board render options: " + err);
}

namespace {
// Pixel bounding box [x0, x1) × [y0, y1) of the paper in the image, from its projected outline.
// Distortion is a continuous, monotonic map inside the image, so the outline bounds the interior.
bool PaperBoundingBox(const Camera& cam, const Eigen::Isometry3d& cam_from_board, const CharucoBoardSpec& s,
                      int* x0, int* y0, int* x1, int* y1) {
  const double b = s.border;
  const Eigen::Vector3d corners[4] = {{-b, -b, 0}, {s.Width() + b, -b, 0}, {s.Width() + b, s.Height() + b, 0},
                                      {-b, s.Height() + b, 0}};
  double umin = 1e30, vmin = 1e30, umax = -1e30, vmax = -1e30;
  constexpr int kSteps = 64;
  for (int e = 0; e < 4; ++e) {
    for (int k = 0; k < kSteps; ++k) {
      const Eigen::Vector3d p = corners[e] + (corners[(e + 1) % 4] - corners[e]) * (double(k) / kSteps);
      const Eigen::Vector3d pc = cam_from_board * p;
      if (pc.z() < 0.05) {  // the board reaches behind the camera: fall back to the whole image
        *x0 = 0, *y0 = 0, *x1 = cam.width, *y1 = cam.height;
        return true;
      }
      const Eigen::Vector2d uv = cam.NormalizedToPixel({pc.x() / pc.z(), pc.y() / pc.z()});
      umin = std::min(umin, uv.x()), umax = std::max(umax, uv.x());
      vmin = std::min(vmin, uv.y()), vmax = std::max(vmax, uv.y());
    }
  }
  *x0 = std::max(0, int(std::floor(umin)) - 2);
  *y0 = std::max(0, int(std::floor(vmin)) - 2);
  *x1 = std::min(cam.width, int(std::ceil(umax)) + 3);
  *y1 = std::min(cam.height, int(std::ceil(vmax)) + 3);
  return *x0 < *x1 && *y0 < *y1;
}
}  // namespace

BoardRenderStats BoardRenderer::RenderInto(const Camera& cam, const Eigen::Isometry3d& world_from_board,
                                           cv::Mat* image) const {
  if (image->type() != CV_8UC3 || image->cols != cam.width || image->rows != cam.height)
    throw InputError("board renderer: the image for camera " + cam.name + " must be CV_8UC3 of the camera's size");
  BoardRenderStats stats;
  Eigen::Isometry3d cam_from_world = Eigen::Isometry3d::Identity();
  cam_from_world.linear() = cam.cam_from_world_R;
  cam_from_world.translation() = cam.cam_from_world_t;
  const Eigen::Isometry3d cam_from_board = cam_from_world * world_from_board;
  const Eigen::Matrix3d R = cam_from_board.linear();
  const Eigen::Vector3d t = cam_from_board.translation();
  const Eigen::Vector3d n = R.col(2);  // board z in the camera frame: into the board
  const double plane_d = n.dot(t);     // plane: n · X = plane_d
  int x0, y0, x1, y1;
  if (!PaperBoundingBox(cam, cam_from_board, spec(), &x0, &y0, &x1, &y1)) return stats;
  // Viewing from the printed side means looking along +z of the board: the camera centre lies on the
  // -z side, i.e. plane_d > 0 (the origin is behind the plane as seen along n).
  const bool front = plane_d > 0;
  const int ns = options_.supersampling;
  const double inv = 1.0 / ns;
  std::vector<int> on_board_rows(cam.height, 0);
  // Exact viewing rays (inverse distortion) at the pixel corners of the bounding box; inside a pixel the
  // normalised coordinates are interpolated bilinearly (the lens map is smooth: the interpolation error is
  // far below 1e-4 px), so each pixel costs four inversions instead of one per sample.
  const int gw = x1 - x0 + 1, gh = y1 - y0 + 1;
  std::vector<Eigen::Vector2d> grid(std::size_t(gw) * gh);
  tbb::parallel_for(tbb::blocked_range<int>(0, gh), [&](const tbb::blocked_range<int>& rows) {
    for (int j = rows.begin(); j < rows.end(); ++j)
      for (int i = 0; i < gw; ++i)
        grid[std::size_t(j) * gw + i] = cam.PixelToNormalized({x0 + i - 0.5, y0 + j - 0.5});
  });
  tbb::parallel_for(tbb::blocked_range<int>(y0, y1), [&](const tbb::blocked_range<int>& rows) {
    for (int v = rows.begin(); v < rows.end(); ++v) {
      cv::Vec3b* row = image->ptr<cv::Vec3b>(v);
      for (int u = x0; u < x1; ++u) {
        const std::size_t g = std::size_t(v - y0) * gw + (u - x0);
        const Eigen::Vector2d &n00 = grid[g], &n10 = grid[g + 1], &n01 = grid[g + gw], &n11 = grid[g + gw + 1];
        double sum = 0;  // board contribution, grey level, summed over hitting samples
        int hits = 0;
        int front_hits = 0;
        for (int sy = 0; sy < ns; ++sy) {
          for (int sx = 0; sx < ns; ++sx) {
            const double a = (sx + 0.5) * inv, b = (sy + 0.5) * inv;
            const Eigen::Vector2d xn = (1 - b) * ((1 - a) * n00 + a * n10) + b * ((1 - a) * n01 + a * n11);
            const Eigen::Vector3d d(xn.x(), xn.y(), 1.0);
            const double nd = n.dot(d);
            if (std::abs(nd) < 1e-12) continue;
            const double s = plane_d / nd;
            if (s <= 0) continue;
            const Eigen::Vector3d p = R.transpose() * (s * d - t);  // board frame
            if (!texture_.OnPaper(p.x(), p.y())) continue;
            ++hits;
            if (front) {
              const double cos_view = std::abs(nd) / d.norm();
              const double light = 1.0 - options_.shading * (1.0 - cos_view);
              const double refl = texture_.Sample(p.x(), p.y());
              sum += light * (options_.ink_level + refl * (options_.paper_level - options_.ink_level));
              ++front_hits;
            } else {
              sum += options_.back_level;
            }
          }
        }
        if (hits == 0) continue;
        if (2 * front_hits > ns * ns) ++on_board_rows[v];
        const double w = double(hits) / (ns * ns);
        const double board_grey = sum / hits;
        for (int c = 0; c < 3; ++c) {
          const double value = w * board_grey + (1.0 - w) * row[u][c];
          row[u][c] = cv::saturate_cast<unsigned char>(value);
        }
      }
    }
  });
  for (int r : on_board_rows) stats.pixels_on_board += r;
  stats.front_visible = front && stats.pixels_on_board > 0;
  return stats;
}

cv::Mat BoardRenderer::Render(const Camera& cam, const Eigen::Isometry3d& world_from_board,
                              const cv::Mat& background, std::uint64_t noise_seed, BoardRenderStats* stats) const {
  cv::Mat image = background.empty() ? PlainBackdrop(cam) : background.clone();
  if (image.cols != cam.width || image.rows != cam.height || image.type() != CV_8UC3)
    throw InputError("board renderer: background for camera " + cam.name + " is not a " +
                     std::to_string(cam.width) + "x" + std::to_string(cam.height) + " colour image");
  const BoardRenderStats s = RenderInto(cam, world_from_board, &image);
  if (stats) *stats = s;
  AddSensorNoise(&image, options_.noise_sigma, noise_seed);
  return image;
}

cv::Mat PlainBackdrop(const Camera& cam) {
  cv::Mat image(cam.height, cam.width, CV_8UC3);
  const double cx = 0.5 * cam.width, cy = 0.5 * cam.height, r2max = cx * cx + cy * cy;
  for (int v = 0; v < cam.height; ++v) {
    const double top = 1.0 - 0.25 * v / cam.height;
    cv::Vec3b* row = image.ptr<cv::Vec3b>(v);
    for (int u = 0; u < cam.width; ++u) {
      const double r2 = ((u - cx) * (u - cx) + (v - cy) * (v - cy)) / r2max;
      const double g = top * (1.0 - 0.2 * r2);
      row[u] = cv::Vec3b(cv::saturate_cast<unsigned char>(170 * g), cv::saturate_cast<unsigned char>(110 * g),
                         cv::saturate_cast<unsigned char>(70 * g));
    }
  }
  return image;
}

void AddSensorNoise(cv::Mat* image, double sigma, std::uint64_t seed) {
  if (sigma <= 0) return;
  cv::Mat noise(image->size(), CV_16SC3);
  cv::RNG rng(seed * 0x9E3779B97F4A7C15ull + 1);
  rng.fill(noise, cv::RNG::NORMAL, 0.0, sigma);
  cv::Mat sum;
  image->convertTo(sum, CV_16SC3);
  sum += noise;
  sum.convertTo(*image, CV_8UC3);
}

}  // namespace hullcap::sim
