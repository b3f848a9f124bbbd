// Analytic shapes (spheres, boxes, capsules and their unions) rendered to exact silhouettes through
// a rig — a pixel is foreground when the ray through its centre (Camera::PixelRay) hits the shape —
// with their exact occupancy (voxel centre inside). Test and benchmark data for the carver.
#pragma once

#include "session/occupancy_io.h"
#include "rigs/rig.h"

#include <opencv2/core/mat.hpp>

#include <memory>
#include <vector>

namespace hullcap::testing {

struct Primitive {
  enum Kind { kCapsule, kBox } kind = kCapsule;
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();  // capsule axis ends (a == b: sphere)
  double radius = 0;                                                         // capsule radius
  Eigen::Vector3d centre = Eigen::Vector3d::Zero(), half = Eigen::Vector3d::Zero();  // axis-aligned box

  static Primitive Sphere(const Eigen::Vector3d& c, double r) { return Capsule(c, c, r); }
  static Primitive Capsule(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r);
  static Primitive Box(const Eigen::Vector3d& centre, const Eigen::Vector3d& half);
  double SignedDistance(const Eigen::Vector3d& p) const;  // metres, negative inside
  bool Hit(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir) const;  // dir unit, half-line
};

struct Shape {
  std::vector<Primitive> parts;  // union
  double SignedDistance(const Eigen::Vector3d& p) const;
  bool Hit(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir) const;
};

// A crude standing figure (torso, head, arms, legs as capsules) centred in the default volume.
Shape StickFigure();

// Unit viewing rays of every pixel of every camera (computed once; PixelRay is iterative).
class RayCache {
 public:
  explicit RayCache(const Rig& rig);
  const Rig& rig() const { return rig_; }
  // Exact silhouettes (CV_8UC1, 255 = shape), one per camera.
  std::vector<cv::Mat> Render(const Shape& shape) const;

 private:
  Rig rig_;
  std::vector<std::vector<Eigen::Vector3f>> rays_;
};

// The shared ray cache of a rig made by MakeRingRig with this image size (built on first use).
const RayCache& RingRayCache(int width, int height);

// Voxels whose centre is inside the shape.
OccupancyGrid ShapeOccupancy(const Shape& shape, const VoxelGrid& grid);

}  // namespace hullcap::testing
