// One camera's silhouette prepared for carving: the camera's projection in float (the exact model
// of rigs/camera.h, lens distortion included), the mask, and its integral image for O(1) footprint
// tests. Built once per frameset and camera; read-only afterwards, so threads share it.
//
// The voxel rule (shared by the dense and the octree carver, so they agree voxel for voxel):
//   project the voxel centre to (u, v) with VoteVoxel(); the camera does not see it ("unseen") when
//   the centre is not in front of the camera, lies beyond the lens model's valid radius, or (u, v)
//   has not all four surrounding pixel centres inside the image (0 <= u < width - 1, same for v);
//   otherwise the mask (0/1) interpolated bilinearly at (u, v) decides: >= threshold = accept.
//   threshold 0.5 puts the outline halfway between foreground and background pixel centres (no
//   bias); a lower threshold moves it outwards by (0.5 - threshold) pixel, which keeps voxel
//   centres that a pixel-centre sampled silhouette cuts off (see docs/carve.md for measurements).
// The cell rule (octree): VoteCell() bounds the projected footprint of every voxel centre in a ball
// conservatively, so kAcceptAll / kRejectAll / kUnseenAll hold for each of those centres under the
// voxel rule; anything else is kMixed.
#pragma once

#include "rigs/camera.h"

#include <opencv2/core/mat.hpp>

#include <cmath>
#include <cstdint>

namespace hullcap {

enum VoxelVote : std::uint8_t { kVoteUnseen = 0, kVoteAccept = 1, kVoteReject = 2 };
enum CellVote : std::uint8_t { kCellUnseenAll = 0, kCellAcceptAll = 1, kCellRejectAll = 2, kCellMixed = 3 };

class SilhouetteView {
 public:
  // An unknown camera (no usable silhouette this frame): every voxel is unseen.
  explicit SilhouetteView(const Camera& camera);
  // mask: CV_8UC1 of the camera's size, non-zero = foreground. Throws InputError naming the camera
  // for a wrong type or size. The mask is shared, not copied: keep it alive while the view is used.
  // threshold: in (0, 1), see the voxel rule.
  SilhouetteView(const Camera& camera, const cv::Mat& mask, float threshold = 0.5f);

  bool known() const { return known_; }
  const Camera& camera() const { return *camera_; }

  VoxelVote VoteVoxel(float X, float Y, float Z) const {
    if (!known_) return kVoteUnseen;
    const float xc = r_[0] * X + r_[1] * Y + r_[2] * Z + t_[0];
    const float yc = r_[3] * X + r_[4] * Y + r_[5] * Z + t_[1];
    const float zc = r_[6] * X + r_[7] * Y + r_[8] * Z + t_[2];
    if (!(zc > kMinDepth)) return kVoteUnseen;
    const float iz = 1.0f / zc;
    const float x = xc * iz, y = yc * iz;
    const float r2 = x * x + y * y;
    if (!(r2 <= r2_valid_)) return kVoteUnseen;
    const float radial = 1.0f + r2 * (k_[0] + r2 * (k_[1] + r2 * k_[4]));
    const float xd = x * radial + 2.0f * k_[2] * x * y + k_[3] * (r2 + 2.0f * x * x);
    const float yd = y * radial + k_[2] * (r2 + 2.0f * y * y) + 2.0f * k_[3] * x * y;
    const float u = fx_ * xd + skew_ * yd + cx_;
    const float v = fy_ * yd + cy_;
    const float fu = std::floor(u), fv = std::floor(v);
    if (!(fu >= 0.0f && fu < width_f_ - 1.0f && fv >= 0.0f && fv < height_f_ - 1.0f)) return kVoteUnseen;
    const float a = u - fu, b = v - fv;
    const std::uint8_t* p = bin_row0_ + std::ptrdiff_t(fv) * bin_step_ + std::ptrdiff_t(fu);
    const float top = float(p[0]) + a * float(int(p[1]) - int(p[0]));
    const float bottom = float(p[bin_step_]) + a * float(int(p[bin_step_ + 1]) - int(p[bin_step_]));
    return top + b * (bottom - top) >= threshold_ ? kVoteAccept : kVoteReject;
  }

  // Every voxel centre within `radius` metres of (X, Y, Z): all accepted, all rejected, all unseen,
  // or mixed (unknown or truly mixed: subdivide).
  CellVote VoteCell(float X, float Y, float Z, float radius) const;

  // The pixel rectangle (inclusive) that VoteCell() tests (the pixels around every projected centre) for that ball; false when the footprint
  // cannot be bounded (too close, behind, or beyond the lens model's valid radius). For tests.
  bool Footprint(float X, float Y, float Z, float radius, int* u0, int* v0, int* u1, int* v1) const;

  // Normalised image radius up to which the lens model is used (beyond: unseen).
  double valid_radius() const { return std::sqrt(double(r2_valid_)); }

 private:
  void InitProjection();
  std::int64_t RectSum(int u0, int v0, int u1, int v1) const {
    const int* top = integral_.ptr<int>(v0);
    const int* bottom = integral_.ptr<int>(v1 + 1);
    return std::int64_t(bottom[u1 + 1]) - bottom[u0] - top[u1 + 1] + top[u0];
  }

  static constexpr float kMinDepth = 1e-3f;  // metres
  const Camera* camera_;
  bool known_ = false;
  float r_[9], t_[3], k_[5];
  float fx_, fy_, cx_, cy_, skew_;
  float width_f_, height_f_;
  float r2_valid_ = 0;
  double pixel_norm_ = 1;  // spectral norm of the 2x2 pixel-from-normalised matrix
  double kabs_[5];         // |k1|, |k2|, |p1|, |p2|, |k3|
  float threshold_ = 0.5f;
  cv::Mat bin_;  // the mask as 0/1
  const std::uint8_t* bin_row0_ = nullptr;
  std::ptrdiff_t bin_step_ = 0;
  cv::Mat integral_;  // CV_32S, (height + 1) x (width + 1), counts of foreground pixels
};

}  // namespace hullcap
