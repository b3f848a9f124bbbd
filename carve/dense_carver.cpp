#include "carve/dense_carver.h"

#include <tbb/blocked_range2d.h>
#include <tbb/combinable.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <climits>
#include <cstdint>

namespace hullcap {

CarveVotes CarveDense(const VoxelGrid& grid, const std::vector<SilhouetteView>& views, const CarveRule& rule) {
  const int nv = int(views.size());
  CarveVotes out;
  out.occupancy.grid = grid;
  out.occupancy.occupied.assign(std::size_t(grid.Count()), 0);
  out.votes_against.assign(std::size_t(nv), 0);
  std::uint8_t* occ = out.occupancy.occupied.data();
  const float ox = float(grid.origin.x()), oy = float(grid.origin.y()), oz = float(grid.origin.z());
  const float s = float(grid.voxel_size);
  // Per thread: votes per view, then the occupied count and the voxel-index box (as 3 + 3 entries).
  tbb::combinable<std::vector<std::int64_t>> votes([nv] {
    std::vector<std::int64_t> v(std::size_t(nv) + 7, 0);
    v[nv + 1] = v[nv + 2] = v[nv + 3] = INT64_MAX;
    v[nv + 4] = v[nv + 5] = v[nv + 6] = -1;
    return v;
  });
  tbb::parallel_for(tbb::blocked_range2d<int>(0, grid.dims.z(), 0, grid.dims.y()), [&](const tbb::blocked_range2d<int>& r) {
    std::vector<std::int64_t>& mine = votes.local();
    std::vector<std::uint8_t> vote(std::size_t(nv), 0);
    for (int k = r.rows().begin(); k < r.rows().end(); ++k) {
      const float Z = oz + (float(k) + 0.5f) * s;
      for (int j = r.cols().begin(); j < r.cols().end(); ++j) {
        const float Y = oy + (float(j) + 0.5f) * s;
        std::uint8_t* row = occ + grid.Index(0, j, k);
        for (int i = 0; i < grid.dims.x(); ++i) {
          const float X = ox + (float(i) + 0.5f) * s;
          int seen = 0, rejects = 0;
          for (int c = 0; c < nv; ++c) {
            vote[c] = views[c].VoteVoxel(X, Y, Z);
            seen += vote[c] != kVoteUnseen;
            rejects += vote[c] == kVoteReject;
          }
          if (rejects > rule.max_rejections || seen < rule.min_views) continue;
          row[i] = 1;
          mine[nv] += 1;
          const std::int64_t idx[3] = {i, j, k};
          for (int a = 0; a < 3; ++a) {
            mine[nv + 1 + a] = std::min(mine[nv + 1 + a], idx[a]);
            mine[nv + 4 + a] = std::max(mine[nv + 4 + a], idx[a]);
          }
          if (rejects)
            for (int c = 0; c < nv; ++c) mine[c] += vote[c] == kVoteReject;
        }
      }
    }
  });
  Eigen::Vector3i lo(INT32_MAX, INT32_MAX, INT32_MAX), hi(-1, -1, -1);
  votes.combine_each([&](const std::vector<std::int64_t>& v) {
    for (int c = 0; c < nv; ++c) out.votes_against[c] += v[c];
    out.occupied += v[nv];
    for (int a = 0; a < 3; ++a) {
      lo[a] = int(std::min<std::int64_t>(lo[a], v[nv + 1 + a]));
      hi[a] = int(std::max<std::int64_t>(hi[a], v[nv + 4 + a]));
    }
  });
  if (out.occupied > 0) {
    out.lo = lo;
    out.hi = hi;
  }
  return out;
}

}  // namespace hullcap
