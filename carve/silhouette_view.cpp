#include "carve/silhouette_view.h"

#include "common/input_error.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace hullcap {

namespace {
// Slack for float rounding: the voxel rule runs in float, the bounds must cover its error.
constexpr float kMarginPx = 0.05f;     // pixels (float error of a projection is ~1e-3 px)
constexpr float kMarginDepth = 1e-4f;  // metres
}  // namespace

SilhouetteView::SilhouetteView(const Camera& camera) : camera_(&camera), known_(false) { InitProjection(); }

SilhouetteView::SilhouetteView(const Camera& camera, const cv::Mat& mask, float threshold)
    : camera_(&camera), known_(true), threshold_(threshold) {
  if (!(threshold > 0.0f && threshold < 1.0f))
    throw InputError("silhouette threshold for camera " + camera.name + " must be in (0, 1)");
  if (mask.empty() || mask.type() != CV_8UC1)
    throw InputError("silhouette of camera " + camera.name + " must be an 8-bit single-channel mask");
  if (mask.cols != camera.width || mask.rows != camera.height)
    throw InputError("silhouette of camera " + camera.name + " is " + std::to_string(mask.cols) + "x" +
                     std::to_string(mask.rows) + " but the camera is " + std::to_string(camera.width) + "x" +
                     std::to_string(camera.height));
  InitProjection();
  // 0/1 mask and its integral image (OpenCV's vectorised versions).
  cv::threshold(mask, bin_, 0, 1, cv::THRESH_BINARY);
  cv::integral(bin_, integral_, CV_32S);
  bin_row0_ = bin_.ptr<std::uint8_t>(0);
  bin_step_ = std::ptrdiff_t(bin_.step[0]);
}

void SilhouetteView::InitProjection() {
  const Camera& c = *camera_;
  for (int i = 0; i < 9; ++i) r_[i] = float(c.cam_from_world_R(i / 3, i % 3));
  for (int i = 0; i < 3; ++i) t_[i] = float(c.cam_from_world_t[i]);
  for (int i = 0; i < 5; ++i) {
    k_[i] = float(c.dist[i]);
    kabs_[i] = std::abs(c.dist[i]);
  }
  fx_ = float(c.K(0, 0));
  fy_ = float(c.K(1, 1));
  cx_ = float(c.K(0, 2));
  cy_ = float(c.K(1, 2));
  skew_ = float(c.K(0, 1));
  width_f_ = float(c.width);
  height_f_ = float(c.height);
  // Spectral norm of [fx s; 0 fy]: sqrt of the largest eigenvalue of A^T A.
  const double a = c.K(0, 0), b = c.K(0, 1), d = c.K(1, 1);
  const double frob2 = a * a + b * b + d * d, det = a * d;
  pixel_norm_ = std::sqrt(0.5 * (frob2 + std::sqrt(std::max(0.0, frob2 * frob2 - 4.0 * det * det))));
  pixel_norm_ *= 1.0 + 1e-6;
  // The lens model is used out to 1.25x the image's corner radius, but never where the radial
  // mapping r -> r * radial(r^2) stops increasing (beyond it distortion folds points back inwards).
  double r_img = 0;
  const double cw = c.width - 0.5, ch = c.height - 0.5;
  for (const Eigen::Vector2d& corner : {Eigen::Vector2d(-0.5, -0.5), Eigen::Vector2d(cw, -0.5),
                                        Eigen::Vector2d(-0.5, ch), Eigen::Vector2d(cw, ch)})
    r_img = std::max(r_img, c.PixelToNormalized(corner).norm());
  double r_valid = 1.25 * r_img;
  const double k1 = c.dist[0], k2 = c.dist[1], k3 = c.dist[4];
  for (int i = 1; i <= 2000; ++i) {
    const double r = r_valid * i / 2000.0, r2 = r * r;
    if (1.0 + r2 * (3.0 * k1 + r2 * (5.0 * k2 + r2 * 7.0 * k3)) < 0.2) {
      r_valid = 0.95 * r;
      break;
    }
  }
  r2_valid_ = float(r_valid * r_valid);
}

bool SilhouetteView::Footprint(float X, float Y, float Z, float radius, int* u0, int* v0, int* u1, int* v1) const {
  const float xc = r_[0] * X + r_[1] * Y + r_[2] * Z + t_[0];
  const float yc = r_[3] * X + r_[4] * Y + r_[5] * Z + t_[1];
  const float zc = r_[6] * X + r_[7] * Y + r_[8] * Z + t_[2];
  const float zmin = zc - radius;
  if (!(zmin > kMinDepth + kMarginDepth)) return false;
  const float rho_xy = std::sqrt(xc * xc + yc * yc);
  // Every point of the ball has depth >= zmin and normalised radius <= r_max.
  const double r_max = (double(rho_xy) + radius) / zmin * (1.0 + 1e-5);
  if (r_max * r_max > double(r2_valid_)) return false;
  // Lipschitz bound of the lens distortion on the disk of radius r_max (radial + tangential terms).
  const double rm2 = r_max * r_max;
  const double lens = 1.0 + rm2 * (3.0 * kabs_[0] + rm2 * (5.0 * kabs_[1] + rm2 * 7.0 * kabs_[4])) +
                      12.0 * (kabs_[2] + kabs_[3]) * r_max;
  // |d(x/z, y/z)/dX| = sqrt(1 + r^2) / z on the ball.
  const double reach = pixel_norm_ * lens * std::sqrt(1.0 + rm2) / zmin * radius + kMarginPx;
  // The centre's projection in exactly the voxel rule's arithmetic.
  const float iz = 1.0f / zc;
  const float x = xc * iz, y = yc * iz;
  const float r2 = x * x + y * y;
  const float radial = 1.0f + r2 * (k_[0] + r2 * (k_[1] + r2 * k_[4]));
  const float xd = x * radial + 2.0f * k_[2] * x * y + k_[3] * (r2 + 2.0f * x * x);
  const float yd = y * radial + k_[2] * (r2 + 2.0f * y * y) + 2.0f * k_[3] * x * y;
  const double u = fx_ * xd + skew_ * yd + cx_;
  const double v = fy_ * yd + cy_;
  // Pixels read by the voxel rule (the four around (u, v)) for any u in [u - reach, u + reach].
  *u0 = int(std::floor(u - reach));
  *u1 = int(std::floor(u + reach)) + 1;
  *v0 = int(std::floor(v - reach));
  *v1 = int(std::floor(v + reach)) + 1;
  return true;
}

CellVote SilhouetteView::VoteCell(float X, float Y, float Z, float radius) const {
  if (!known_) return kCellUnseenAll;
  int u0, v0, u1, v1;
  if (!Footprint(X, Y, Z, radius, &u0, &v0, &u1, &v1)) {
    // Unbounded footprint: the ball may still be entirely behind the camera or beyond the valid radius.
    const float xc = r_[0] * X + r_[1] * Y + r_[2] * Z + t_[0];
    const float yc = r_[3] * X + r_[4] * Y + r_[5] * Z + t_[1];
    const float zc = r_[6] * X + r_[7] * Y + r_[8] * Z + t_[2];
    if (zc + radius + kMarginDepth <= kMinDepth) return kCellUnseenAll;
    const double zmax = double(zc) + radius;
    const double rho_min = std::sqrt(double(xc) * xc + double(yc) * yc) - radius;
    if (zc - radius > kMinDepth + kMarginDepth && rho_min > 0) {
      const double r_min = rho_min / zmax * (1.0 - 1e-5);
      if (r_min * r_min > double(r2_valid_)) return kCellUnseenAll;
    }
    return kCellMixed;
  }
  const int w = camera_->width, h = camera_->height;
  // Unseen when every centre has floor(u) < 0 (u1 - 1 < 0) or floor(u) >= w - 1 (u0 >= w - 1).
  if (u1 < 1 || v1 < 1 || u0 >= w - 1 || v0 >= h - 1) return kCellUnseenAll;
  if (u0 < 0 || v0 < 0 || u1 >= w || v1 >= h) return kCellMixed;
  const std::int64_t sum = RectSum(u0, v0, u1, v1);
  if (sum == 0) return kCellRejectAll;
  if (sum == std::int64_t(u1 - u0 + 1) * (v1 - v0 + 1)) return kCellAcceptAll;
  return kCellMixed;
}

}  // namespace hullcap
