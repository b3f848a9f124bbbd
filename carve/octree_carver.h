// Hierarchical (octree) shape-from-silhouette carving. The grid is tiled by top-level cells of
// 2^L voxels; each cell's voxel centres are bounded by a ball whose projected footprint is tested
// conservatively against every camera's integral image (SilhouetteView::VoteCell):
//   - more than max_rejections cameras see only background  -> the whole cell is empty;
//   - every camera that sees it sees only foreground         -> the whole cell is full;
//   - else the cameras that were undecided are re-tested on the 8 children, down to single
//     voxels, which are decided by SilhouetteView::VoteVoxel exactly as the dense carver does.
// A camera's verdict on a cell holds for all its children, so only undecided cameras are re-tested:
// the cost follows the silhouettes' boundaries, not the volume. Top-level cells run in parallel (TBB).
// The result equals CarveDense's voxel for voxel, votes_against included.
#pragma once

#include "carve/carve_votes.h"

#include <vector>

namespace hullcap {

// top_cell_voxels: a power of two >= 2. At most 64 views.
CarveVotes CarveOctree(const VoxelGrid& grid, const std::vector<SilhouetteView>& views, const CarveRule& rule,
                       int top_cell_voxels = 16);

}  // namespace hullcap
