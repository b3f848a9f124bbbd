#include "carve/carve_options.h"

#include "common/input_error.h"

#include <cmath>

namespace hullcap {

const char* ToString(CarverKind kind) { return kind == CarverKind::kDense ? "dense" : "octree"; }

CarverKind ParseCarverKind(const std::string& text) {
  if (text == "octree") return CarverKind::kOctree;
  if (text == "dense") return CarverKind::kDense;
  throw InputError("carver '" + text + "' is unknown: use 'octree' or 'dense'");
}

std::string CarveOptions::Check() const {
  if (!(voxel_size >= 0.001 && voxel_size <= 0.2)) return "voxel_size must be between 0.001 and 0.2 metres";
  if (max_rejections < 0 || max_rejections > 8) return "max_rejections must be between 0 and 8";
  if (min_views <= max_rejections) return "min_views must be larger than max_rejections";
  if (!(accept_threshold > 0.0 && accept_threshold < 1.0)) return "accept_threshold must be between 0 and 1 (exclusive)";
  if (dilate_pixels < 0 || dilate_pixels > 8) return "dilate_pixels must be between 0 and 8";
  if (top_cell_voxels < 2 || top_cell_voxels > 256 || (top_cell_voxels & (top_cell_voxels - 1)) != 0)
    return "top_cell_voxels must be a power of two between 2 and 256";
  if (!(suspect_fraction > 0 && suspect_fraction <= 1)) return "suspect_fraction must be in (0, 1]";
  if (mesh_smoothing < 0 || mesh_smoothing > 4) return "mesh_smoothing must be between 0 and 4";
  return {};
}

}  // namespace hullcap
