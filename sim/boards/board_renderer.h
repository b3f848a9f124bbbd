// Renders a ChArUco board through any rig camera, exactly: the camera's viewing rays (inverse
// distortion, Camera::PixelToNormalized — the rays of Camera::PixelRay) are computed at every pixel
// corner and interpolated to n×n sub-pixel samples, each intersected with the board plane; the printed
// texture is sampled bilinearly and the samples averaged (anti-aliasing). The board's back is a plain grey card. Everything outside the board is the
// background (a plain studio backdrop, or any image the caller passes, e.g. a clean plate).
#pragma once

#include "rigs/camera.h"
#include "sim/boards/charuco_board.h"

#include <Eigen/Geometry>
#include <opencv2/core/mat.hpp>

#include <cstdint>
#include <string>

namespace hullcap::sim {

struct BoardRenderOptions {
  int supersampling = 3;          // n: n×n samples per pixel, 1..8
  double noise_sigma = 2.0;       // Gaussian sensor noise, 8-bit levels (0 = off)
  double paper_level = 225.0;     // grey level of lit paper facing the camera
  double ink_level = 20.0;        // grey level of the printed black
  double back_level = 90.0;       // grey level of the board's unprinted back
  double shading = 0.25;          // fraction of brightness lost at grazing view (Lambert-like falloff)
  int texture_pixels_per_square = 120;
  std::string Check() const;
};

struct BoardRenderStats {
  int pixels_on_board = 0;     // pixels more than half covered by the printed face
  bool front_visible = false;  // the printed face is towards the camera and inside the image
};

class BoardRenderer {
 public:
  BoardRenderer(const CharucoBoardSpec& spec, const BoardRenderOptions& options);
  const CharucoBoardSpec& spec() const { return texture_.spec(); }

  // Draws the board over `image` (CV_8UC3 of the camera's size), without noise.
  BoardRenderStats RenderInto(const Camera& camera, const Eigen::Isometry3d& world_from_board,
                              cv::Mat* image) const;
  // Background (or the plain backdrop when `background` is empty), board, then sensor noise.
  cv::Mat Render(const Camera& camera, const Eigen::Isometry3d& world_from_board, const cv::Mat& background,
                 std::uint64_t noise_seed, BoardRenderStats* stats = nullptr) const;

 private:
  BoardTexture texture_;
  BoardRenderOptions options_;
};

// A plain studio backdrop: blue-grey, brighter towards the top, with a soft vignette (no noise).
cv::Mat PlainBackdrop(const Camera& camera);
// Adds Gaussian noise of `sigma` 8-bit levels, reproducibly from `seed`.
void AddSensorNoise(cv::Mat* image, double sigma, std::uint64_t seed);

}  // namespace hullcap::sim
