// A limb's axis in 3D, measured on the hull: the limb's voxels are ordered by their geodesic
// distance (inside the limb) from where the limb meets the trunk; the centroids of successive
// distance bands are the limb's centreline, root to tip, whatever direction the limb takes (a
// forearm pointing at the camera is as long as one hanging down). A bent joint is where the
// centreline is best explained by two straight lines; its centre is where the two lines meet,
// since both bones' axes pass through it.
#pragma once

#include "skeleton/scan/scan_view.h"

#include <Eigen/Core>

#include <cmath>
#include <cstdint>
#include <vector>

namespace hullcap {

// A straight line: a point and a unit direction.
struct AxisLine {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();
  double rms = 0;  // RMS distance of the fitted points from the line, metres
  // The line's point nearest to p.
  Eigen::Vector3d Nearest(const Eigen::Vector3d& p) const { return point + direction * (p - point).dot(direction); }
  // The line's point at height z (a nearly horizontal line: its point 1e6 x (z - point.z) along).
  Eigen::Vector3d AtZ(double z) const {
    return point + direction * ((z - point.z()) / (std::abs(direction.z()) > 1e-6 ? direction.z() : 1e-6));
  }
};

// Least-squares line through points [first, last); its direction runs from the first point towards
// the last.
AxisLine FitAxisLine(const std::vector<Eigen::Vector3d>& points, int first, int last);

struct LimbAxis {
  bool ok = false;
  std::vector<Eigen::Vector3d> centre;  // canonical (l, d, z), one per distance band, root to tip
  std::vector<double> distance;         // geodesic distance of each band's middle from the root, metres
  std::vector<int> voxels;              // voxels per band
  Eigen::Vector3d tip = Eigen::Vector3d::Zero();  // centroid of the farthest voxels (the last 1 cm)
  double length = 0;                    // geodesic distance of the farthest voxel, metres
  int voxel_count = 0;
};

// member: one byte per voxel of `volume` (same indexing): 0 = not the limb, 1 = the limb, 2 = the
// limb where it may meet the trunk. The root is the voxels marked 2 that touch an occupied voxel
// of the volume outside the limb (where the limb meets the trunk; a hand touching the thigh is not
// a root); the distance is the 26-neighbour chamfer distance inside the limb. band: width of the
// distance bands, metres. Voxels the root cannot reach inside the limb are ignored.
LimbAxis TraceLimbAxis(const CanonicalVolume& volume, const std::vector<std::uint8_t>& member, double band = 0.01);

struct LimbBend {
  bool found = false;        // a two-line fit was possible (enough points on both sides)
  double angle_deg = 0;      // between the proximal and distal lines
  int split = 0;             // first centreline index of the distal line
  AxisLine proximal, distal;
  Eigen::Vector3d joint = Eigen::Vector3d::Zero();  // the midpoint of the two lines' closest points
  double gap = 0;            // distance between those closest points, metres
};

// The best split of centreline points [first, last) into two straight lines (least total squared
// distance), each with at least min_points points; points within `exclude` metres (along the
// centreline) of the split are left out of both fits, as the skin rounds a bent joint's corner.
LimbBend FindLimbBend(const std::vector<Eigen::Vector3d>& centre, int first, int last, int min_points = 4,
                      double exclude = 0.0);

}  // namespace hullcap
