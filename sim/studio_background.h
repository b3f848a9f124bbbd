// The empty blue-screen studio: a chroma-blue floor (z = 0) inside a cylindrical chroma-blue
// cyclorama wall around the capture volume, lit unevenly; above the wall a dark grey ceiling.
#pragma once

#include "rigs/rig.h"

#include <Eigen/Core>

namespace hullcap::sim {

struct StudioGeometry {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  // wall axis (the capture volume's centre), world metres
  double wall_radius = 4.5;                          // metres; 1 m behind the farthest camera
  double wall_height = 8.0;                          // metres
  static StudioGeometry For(const Rig& rig);
};

// What a world ray (origin inside the wall) sees in the empty studio; colour BGR, 0..255.
// Without uneven lighting the floor and the walls are flat chroma blue; `gradient` scales the
// floor's, the wall's and the side-to-side light gradients (1 = the default studio).
Eigen::Vector3f StudioColour(const StudioGeometry& studio, const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                             bool uneven_lighting, double gradient = 1.0);
// The point where a ray meets the floor inside the wall, if it does.
bool FloorHit(const StudioGeometry& studio, const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
              Eigen::Vector3d* hit);

}  // namespace hullcap::sim
