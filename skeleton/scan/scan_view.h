// The scan body in its canonical frame and the paper's "virtual camera": an orthographic view from
// the front of the performer (hierarchical-ICP paper, section 2.2).
//
// Canonical coordinates (l, d, z), metres: l along the performer's left, d along their viewing
// direction (forward), z = world z (up). Their origin is the body's centroid projected on the floor
// plane z = 0. (l, d, z) is a mirror of a right-handed frame, chosen so that the frontal picture's
// columns run along +l, as a camera facing the performer sees them (their right on the picture's left).
//
// The canonical volume resamples the body's occupancy (nearest voxel) on a grid of the hull's voxel
// size aligned with these axes. The frontal view projects it along d: a pixel is body when any voxel
// of its column is occupied; it keeps the column's front and back extent, so each pixel has the
// body's own depth (the centre of its cross-section along d).
#pragma once

#include "session/occupancy_io.h"
#include "skeleton/scan/scan_body.h"

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include <cstdint>
#include <vector>

namespace hullcap {

struct CanonicalVolume {
  Eigen::Vector3d world_origin = Eigen::Vector3d::Zero();  // world point of canonical (0, 0, 0)
  Eigen::Vector3d left = -Eigen::Vector3d::UnitX(), forward = -Eigen::Vector3d::UnitY(), up = Eigen::Vector3d::UnitZ();
  double spacing = 0.005;                           // metres
  Eigen::Vector3d min = Eigen::Vector3d::Zero();    // canonical coordinates of voxel (0, 0, 0)'s centre
  Eigen::Vector3i dims = Eigen::Vector3i::Zero();   // i along l, j along d, k along z
  std::vector<std::uint8_t> occupied;               // i + nx * (j + ny * k)

  bool Inside(int i, int j, int k) const {
    return i >= 0 && j >= 0 && k >= 0 && i < dims.x() && j < dims.y() && k < dims.z();
  }
  bool At(int i, int j, int k) const {
    return Inside(i, j, k) && occupied[std::size_t(i) + std::size_t(dims.x()) * (j + std::size_t(dims.y()) * k)];
  }
  Eigen::Vector3d Centre(int i, int j, int k) const { return min + spacing * Eigen::Vector3d(i, j, k); }
  // Voxel index nearest to canonical coordinates c.
  Eigen::Vector3i IndexOf(const Eigen::Vector3d& c) const;
  Eigen::Vector3d ToWorld(const Eigen::Vector3d& c) const { return world_origin + c.x() * left + c.y() * forward + c.z() * up; }
  Eigen::Vector3d FromWorld(const Eigen::Vector3d& w) const {
    const Eigen::Vector3d r = w - world_origin;
    return {r.dot(left), r.dot(forward), r.dot(up)};
  }
  Eigen::Vector3d DirectionToWorld(const Eigen::Vector3d& c) const { return c.x() * left + c.y() * forward + c.z() * up; }
};

// Resamples the body (ExtractScanBody's cropped component) into the canonical frame of `frame`.
CanonicalVolume ResampleCanonical(const OccupancyGrid& body, const ScanBody& frame);

// The frontal orthographic view. Pixel (u, v): column u <-> l = l0 + u * pixel, row v <-> z = z0 - v * pixel
// (row 0 at the top). front/back: the largest and smallest d index of the column's occupied voxels
// (-1 where the pixel is background).
struct FrontalView {
  cv::Mat mask;    // CV_8UC1, 255 = body
  cv::Mat front;   // CV_16SC1, j index of the frontmost occupied voxel
  cv::Mat back;    // CV_16SC1, j index of the backmost one
  double pixel = 0.005;
  double l0 = 0, z0 = 0;  // canonical l of column 0's centre, z of row 0's centre
  double d0 = 0;          // canonical d of j index 0
  int cols() const { return mask.cols; }
  int rows() const { return mask.rows; }
  double L(double u) const { return l0 + u * pixel; }
  double Z(double v) const { return z0 - v * pixel; }
  double U(double l) const { return (l - l0) / pixel; }
  double V(double z) const { return (z0 - z) / pixel; }
  bool Body(int u, int v) const { return u >= 0 && v >= 0 && u < mask.cols && v < mask.rows && mask.at<std::uint8_t>(v, u); }
  // Canonical d of the middle of the column's occupied extent at (u, v), or NaN for background.
  double DepthCentre(int u, int v) const;
};

FrontalView RenderFrontal(const CanonicalVolume& volume);

}  // namespace hullcap
