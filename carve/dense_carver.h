// The reference carver: every voxel centre projected into every camera (SilhouetteView's voxel
// rule), no hierarchy and no early exit. O(voxels x cameras); parallel over grid rows with TBB.
#pragma once

#include "carve/carve_votes.h"

#include <vector>

namespace hullcap {

CarveVotes CarveDense(const VoxelGrid& grid, const std::vector<SilhouetteView>& views, const CarveRule& rule);

}  // namespace hullcap
