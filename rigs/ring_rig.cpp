#include "rigs/ring_rig.h"

#include "common/input_error.h"

#include <cmath>
#include <cstdio>

namespace hullcap {

std::string RingRigOptions::Check() const {
  if (ring_heights.empty()) return "ring_heights: at least one ring is needed";
  if (cameras_per_ring < 1) return "cameras_per_ring must be at least 1";
  if (!(radius > 0)) return "radius must be positive (metres)";
  if (width < 16 || height < 16) return "width/height must be at least 16 pixels";
  if (!(margin >= 0 && margin < 0.4)) return "margin must be in [0, 0.4)";
  if (!((capture_volume.max.array() > capture_volume.min.array()).all()))
    return "capture_volume: max must exceed min on every axis";
  return {};
}

Rig MakeRingRig(const RingRigOptions& o) {
  if (const std::string err = o.Check(); !err.empty()) throw InputError("ring rig options: " + err);
  Rig rig;
  rig.name = o.name;
  rig.capture_volume = o.capture_volume;
  const Eigen::Vector3d centre = o.capture_volume.Centre();
  const double kPi = 3.14159265358979323846;
  int index = 0;
  double focal = 1e12;
  for (std::size_t ring = 0; ring < o.ring_heights.size(); ++ring) {
    // Alternate rings are staggered by half a step so the cameras interleave in azimuth.
    const double offset = (ring % 2) ? kPi / o.cameras_per_ring : 0.0;
    for (int k = 0; k < o.cameras_per_ring; ++k, ++index) {
      const double az = offset + 2.0 * kPi * k / o.cameras_per_ring;
      const Eigen::Vector3d C(centre.x() + o.radius * std::cos(az), centre.y() + o.radius * std::sin(az),
                              o.ring_heights[ring]);
      const Eigen::Vector3d target(centre.x(), centre.y(), o.look_at_height);
      const Eigen::Vector3d z = (target - C).normalized();                  // optical axis
      const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();  // image right
      const Eigen::Vector3d y = z.cross(x);                                  // image down
      Camera cam;
      char buf[32];
      std::snprintf(buf, sizeof buf, "cam%02d", index);
      cam.name = buf;
      std::snprintf(buf, sizeof buf, "%s%04d", o.serial_prefix.c_str(), index);
      cam.serial = buf;
      cam.width = o.width;
      cam.height = o.height;
      cam.cam_from_world_R.row(0) = x.transpose();
      cam.cam_from_world_R.row(1) = y.transpose();
      cam.cam_from_world_R.row(2) = z.transpose();
      cam.cam_from_world_t = -cam.cam_from_world_R * C;
      // Per-camera variation: deterministic, within a few percent.
      const double v = 1.0 + 0.05 * std::sin(1.7 * index + 0.3);
      cam.dist = {o.k1 * v, o.k2 * (2.0 - v), o.p1 * v, o.p2 * v, o.k3};
      // Largest focal length that keeps every volume corner (and edge midpoints) inside the margin.
      double max_x = 0, max_y = 0;
      for (int i = 0; i < 27; ++i) {
        const Eigen::Vector3d f(0.5 * (i % 3), 0.5 * ((i / 3) % 3), 0.5 * (i / 9));
        const Eigen::Vector3d p = o.capture_volume.min + f.cwiseProduct(o.capture_volume.Size());
        const Eigen::Vector3d pc = cam.cam_from_world_R * p + cam.cam_from_world_t;
        max_x = std::max(max_x, std::abs(pc.x() / pc.z()));
        max_y = std::max(max_y, std::abs(pc.y() / pc.z()));
      }
      // Barrel distortion (k1 < 0) pulls points inwards, so the undistorted bound is conservative.
      const double half_w = 0.5 * o.width * (1.0 - 2.0 * o.margin);
      const double half_h = 0.5 * o.height * (1.0 - 2.0 * o.margin);
      focal = std::min(focal, std::floor(std::min(half_w / max_x, half_h / max_y)));
      rig.cameras.push_back(cam);
    }
  }
  // One lens for the whole studio: the shortest focal length any camera needs.
  for (Camera& cam : rig.cameras) cam.K << focal, 0, 0.5 * (o.width - 1), 0, focal, 0.5 * (o.height - 1), 0, 0, 1;
  return rig;
}

}  // namespace hullcap
