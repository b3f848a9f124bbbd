// Options of the visual-hull carver (docs/carve.md). Defaults suit a 16-camera studio at 1 cm.
#pragma once

#include <string>

namespace hullcap {

enum class CarverKind {
  kOctree,  // hierarchical coarse-to-fine carving: cost follows the body's surface
  kDense,   // every voxel centre projected into every camera: the reference
};
const char* ToString(CarverKind kind);           // "octree", "dense"
CarverKind ParseCarverKind(const std::string& text);  // throws InputError naming the value

struct CarveOptions {
  double voxel_size = 0.01;   // voxel edge, metres (0.005 for scans); the grid is VoxelGrid::Over(volume)
  CarverKind carver = CarverKind::kOctree;
  // A voxel is kept when at most `max_rejections` of the cameras that see it put its centre on
  // background (0 = strict visual hull; 1 survives one bad silhouette) ...
  int max_rejections = 0;
  // ... and at least `min_views` cameras see it (its centre projects into their image). Must exceed
  // max_rejections, so a kept voxel was accepted by at least one camera.
  int min_views = 2;
  // A camera accepts a voxel when its silhouette, interpolated bilinearly at the projected centre,
  // is >= accept_threshold (0..1, exclusive). 0.5 is unbiased; silhouettes sample the body at pixel
  // centres, so voxel centres within half a pixel inside the outline fall on background at 0.5 —
  // a lower threshold moves the outline out by (0.5 - threshold) px (measurements: docs/carve.md).
  double accept_threshold = 0.2;
  int dilate_pixels = 0;      // dilate silhouettes by this many pixels (3x3 steps) before carving
  int top_cell_voxels = 16;   // octree: edge of the top-level cells, voxels; a power of two, 2..256
  // A camera whose silhouette voted against more than this fraction of the final hull is named as
  // suspect (only measurable with max_rejections >= 1: with 0 every hull voxel had every vote).
  double suspect_fraction = 0.02;
  bool floor_is_boundary = false;  // touching the bottom face (z = min) is normal: the performer stands on it
  // Outputs.
  bool surface = true;        // surface voxels as points with outward normals
  bool mesh = true;           // watertight triangle mesh (flying edges over the occupancy)
  int mesh_smoothing = 1;     // passes of a [1 2 1]/4 filter per axis on the occupancy before meshing (0..4)

  // Empty when valid, else a sentence naming the wrong field.
  std::string Check() const;
};

}  // namespace hullcap
