#include "sim/studio_background.h"

#include <algorithm>
#include <cmath>

namespace hullcap::sim {

StudioGeometry StudioGeometry::For(const Rig& rig) {
  StudioGeometry s;
  s.centre = rig.capture_volume.Centre().head<2>();
  double farthest = 0;
  for (const Camera& c : rig.cameras) farthest = std::max(farthest, (c.Centre().head<2>() - s.centre).norm());
  s.wall_radius = std::max(3.5, farthest + 1.0);
  s.wall_height = std::max(8.0, 2.0 * s.wall_radius);
  return s;
}

bool FloorHit(const StudioGeometry& s, const Eigen::Vector3d& o, const Eigen::Vector3d& d, Eigen::Vector3d* hit) {
  if (!(d.z() < 0) || o.z() <= 0) return false;
  const double t = -o.z() / d.z();
  const Eigen::Vector3d p = o + t * d;
  if ((p.head<2>() - s.centre).norm() >= s.wall_radius) return false;
  *hit = p;
  return true;
}

Eigen::Vector3f StudioColour(const StudioGeometry& s, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                             bool uneven, double gradient) {
  // Chroma blue (sRGB about 24, 70, 186), BGR order.
  const Eigen::Vector3f blue(186.0f, 70.0f, 24.0f);
  Eigen::Vector3d floor;
  double light = 1.0;
  Eigen::Vector2d rel = Eigen::Vector2d::Zero();
  if (FloorHit(s, o, d, &floor)) {
    rel = floor.head<2>() - s.centre;
    // Brighter under the lights in the middle, joining the wall's level at the cove.
    const double r = rel.norm() / s.wall_radius;
    light = 0.86 + 0.10 * gradient * (1.0 - r * r);
  } else {
    // Ray against the wall cylinder (origin inside it: one positive root).
    const Eigen::Vector2d q = o.head<2>() - s.centre, e = d.head<2>();
    const double a = e.squaredNorm(), b = 2 * q.dot(e), c = q.squaredNorm() - s.wall_radius * s.wall_radius;
    const double disc = b * b - 4 * a * c;
    if (a < 1e-15 || disc < 0) return Eigen::Vector3f(42, 40, 40);
    const double t = (-b + std::sqrt(disc)) / (2 * a);
    const Eigen::Vector3d w = o + t * d;
    if (w.z() > s.wall_height || t <= 0) return Eigen::Vector3f(42, 40, 40);  // dark ceiling
    rel = w.head<2>() - s.centre;
    // Darker towards the top of the wall, away from the lights.
    light = 0.86 - 0.16 * gradient * std::clamp(w.z() / 4.0, 0.0, 1.0);
  }
  if (!uneven) return blue * 0.9f;
  // One side of the studio better lit: cos(azimuth - 0.6) without the trigonometry.
  const double r = rel.norm();
  if (r > 1e-9) light *= 1.0 + 0.12 * gradient * (rel.x() * 0.8253356149 + rel.y() * 0.5646424734) / r;
  return blue * float(light);
}

}  // namespace hullcap::sim
