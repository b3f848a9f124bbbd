// A calibrated pinhole camera with OpenCV's five-parameter lens distortion.
//
// Conventions (docs/architecture.md, "Frames and units"):
//   x_cam = cam_from_world_R * X_world + cam_from_world_t       (metres)
//   world: Z up, floor at z = 0; camera: OpenCV axes (x right, y down, z forward).
//   Pixels: (u, v) with (0, 0) the centre of the top-left pixel.
//   Distortion (k1, k2, p1, p2, k3) as cv::projectPoints applies it.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

namespace hullcap {

struct Camera {
  std::string name;    // unique within a rig, e.g. "cam00"; also the frames/ folder name
  std::string serial;  // device serial (GigE Vision), maps the rig to physical cameras
  int width = 0;       // image size in pixels
  int height = 0;
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();  // intrinsics [fx s cx; 0 fy cy; 0 0 1], pixels
  std::array<double, 5> dist{0, 0, 0, 0, 0};       // k1, k2, p1, p2, k3
  Eigen::Matrix3d cam_from_world_R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d cam_from_world_t = Eigen::Vector3d::Zero();  // metres

  double fx() const { return K(0, 0); }
  double fy() const { return K(1, 1); }
  double cx() const { return K(0, 2); }
  double cy() const { return K(1, 2); }
  bool HasDistortion() const;

  // Camera centre in world coordinates (metres).
  Eigen::Vector3d Centre() const;
  // Point in the camera frame.
  Eigen::Vector3d ToCamera(const Eigen::Vector3d& X_world) const {
    return cam_from_world_R * X_world + cam_from_world_t;
  }

  // Distorts normalised image coordinates (x/z, y/z) and maps them to pixels.
  Eigen::Vector2d NormalizedToPixel(const Eigen::Vector2d& xn) const;
  // Inverse of NormalizedToPixel (iterative; accurate to ~1e-10 px within the image).
  Eigen::Vector2d PixelToNormalized(const Eigen::Vector2d& uv) const;

  // Projects a world point. Returns false (and leaves *uv untouched) when the point is not in
  // front of the camera (z <= min_depth). The pixel may lie outside the image; use InImage().
  bool Project(const Eigen::Vector3d& X_world, Eigen::Vector2d* uv, double min_depth = 1e-6) const;
  bool InImage(const Eigen::Vector2d& uv) const {
    return uv.x() >= -0.5 && uv.y() >= -0.5 && uv.x() < width - 0.5 && uv.y() < height - 0.5;
  }

  // Batch projection of n points (xyz interleaved, float, world metres) to pixels (uv interleaved).
  // in_front[i] is 1 when point i has positive depth; its uv is then valid. Parallel for large n.
  // Agrees with Project() to float precision; this is the carver's hot path.
  void ProjectBatch(const float* xyz, std::size_t n, float* uv, std::uint8_t* in_front) const;

  // Viewing ray of a pixel: unit direction in world coordinates, starting at Centre().
  Eigen::Vector3d PixelRay(const Eigen::Vector2d& uv) const;
};

}  // namespace hullcap
