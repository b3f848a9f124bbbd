// The performer's body in a scan hull and its canonical orientation (the first step of the
// hierarchical-ICP paper's skeleton fitting, section 2.2: a principal-axis analysis).
//
// The hull is split into 6-connected components; the largest is the performer. The checks of a
// usable scan happen here: an empty hull, a second person (another large component), a body that
// reaches a side or the top of the capture volume (cut off), a body of implausible size. World Z is
// up (the studio knows it), so the facing direction comes from a PCA of the occupied voxels in the
// floor plane: in the scan pose (arms and legs spread in the frontal plane) the largest spread is
// left-right, and forward is perpendicular to it. The front/back ambiguity is resolved by the feet,
// which point forward (the feet's voxels lie ahead of the shins'); the result is then checked
// against the studio's known scan facing direction.
#pragma once

#include "session/occupancy_io.h"
#include "skeleton/scan/scan_status.h"

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

namespace hullcap {

struct ScanBodyOptions {
  // The direction the performer is asked to face in a scan (world, horizontal; normalised). The
  // simulated studio's performers face -Y.
  Eigen::Vector3d scan_facing = Eigen::Vector3d(0, -1, 0);
  double facing_tolerance_deg = 30;    // the found facing may differ this much from scan_facing
  double min_body_volume_m3 = 0.02;    // a smaller largest component is not a person (m^3)
  double second_person_fraction = 0.2; // another component at least this fraction of the body: two people
  double min_height = 1.2;             // metres, the body's standing height range
  double max_height = 2.3;
  // Floor-plane PCA: the left-right variance must exceed the front-back variance by this factor,
  // or the frontal plane is not defined (arms not spread, a crouch, a sideways blob).
  double min_spread_ratio = 1.5;
  // Feet: their mean must lie at least this far ahead of the shins' to tell front from back (m).
  double min_feet_offset = 0.01;
  bool floor_is_boundary = false;  // touching the grid's bottom (the floor) is normal
  std::string Check() const;       // empty when valid, else a sentence naming the field
};

struct ScanBody {
  ScanStatus status = ScanStatus::kOk;
  std::string reason;                 // a sentence when status != kOk
  std::vector<std::string> warnings;  // e.g. small debris dropped, feet inconclusive

  // Only the performer's component, on a grid cropped to its bounding box plus one empty voxel
  // (same voxel size and alignment as the hull).
  OccupancyGrid body;
  std::int64_t body_voxels = 0;
  double body_volume_m3 = 0;
  std::vector<std::int64_t> component_voxels;  // the largest components, voxels, descending (<= 8)
  std::vector<std::string> touched_faces;      // "-x", "+x", "-y", "+y", "+z" (and "-z" if the floor counts)
  Eigen::Vector3d bbox_min = Eigen::Vector3d::Zero(), bbox_max = Eigen::Vector3d::Zero();  // world, voxel faces
  double height = 0;  // bbox_max.z() - bbox_min.z(), metres

  // Canonical orientation (world unit vectors): forward = the performer's viewing direction,
  // right = forward x up (the performer's right), up = world Z. centroid: of the body's voxels.
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  Eigen::Vector3d forward = Eigen::Vector3d(0, -1, 0);
  Eigen::Vector3d right = Eigen::Vector3d(1, 0, 0);
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  double spread_ratio = 0;        // left-right over front-back variance in the floor plane
  double feet_offset = 0;         // feet mean ahead of the shins' mean along `forward`, metres
  double facing_error_deg = 0;    // angle between forward and options.scan_facing
};

// Throws InputError for bad options or an occupancy whose size does not match its grid.
ScanBody ExtractScanBody(const OccupancyGrid& hull, const ScanBodyOptions& options = {});

// "+x" etc. of the faces of `grid` that occupied voxels of `occupancy` reach.
std::vector<std::string> TouchedFaces(const OccupancyGrid& occupancy, bool include_floor);

}  // namespace hullcap
