// The buffers one frame's fit works in, kept from frame to frame so their memory is reused: one
// workspace per thread (FitFrame's overload takes one; TrackSession keeps one per worker thread).
// Nothing in it carries over from one frame's result to the next: FitFrame refills what it uses.
#pragma once

#include "icp/articulated_refinement.h"
#include "icp/coarse_rotations.h"

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace hullcap {

struct FitWorkspace {
  SparseData data;                           // the frame's points thinned to data_spacing, with their tree
  std::vector<std::uint8_t> claimed;         // the hierarchy's mask of data points explained so far
  std::vector<std::uint8_t> others;          // limb recovery: the points the rest of the body explains
  std::vector<std::uint8_t> chain_claimed;   // limb recovery: ... and those the refitted chain claims
  // Coarse grids for a spec the model has not prepared, computed when a joint first needs one.
  std::vector<std::vector<Eigen::Matrix3d>> coarse_rotations;
  std::vector<std::uint8_t> coarse_ready;    // per joint: coarse_rotations[j] is this frame's
};

}  // namespace hullcap
