#include "carve/octree_carver.h"

#include "common/input_error.h"

#include <tbb/combinable.h>
#include <tbb/parallel_for.h>

#include <array>
#include <climits>
#include <cstdint>
#include <cmath>
#include <cstring>

namespace hullcap {

namespace {

using Mask = std::uint64_t;
constexpr int kMaxViews = 64;
struct Votes {
  std::array<std::int64_t, kMaxViews> against{};
  std::int64_t occupied = 0;
  Eigen::Vector3i lo{INT32_MAX, INT32_MAX, INT32_MAX}, hi{-1, -1, -1};
  void Add(int i0, int j0, int k0, int i1, int j1, int k1) {  // the box [i0, i1] x ... (inclusive)
    occupied += std::int64_t(i1 - i0 + 1) * (j1 - j0 + 1) * (k1 - k0 + 1);
    lo = lo.cwiseMin(Eigen::Vector3i(i0, j0, k0));
    hi = hi.cwiseMax(Eigen::Vector3i(i1, j1, k1));
  }
};

#ifndef HULLCAP_OCTREE_DIRECT_LEVEL
#define HULLCAP_OCTREE_DIRECT_LEVEL 1
#endif
constexpr int kDirectLevel = HULLCAP_OCTREE_DIRECT_LEVEL;

struct Octree {
  const VoxelGrid& grid;
  const std::vector<SilhouetteView>& views;
  CarveRule rule;
  std::uint8_t* occ;
  float ox, oy, oz, s;
  int nx, ny, nz;

  // Cameras in `mixed` are undecided for this cell; `rejected` saw only background in an ancestor;
  // `seen` counts the decided cameras that see every voxel of the cell.
  void Visit(int i0, int j0, int k0, int level, Mask mixed, Mask rejected, int seen, Votes& votes) const {
    if (level == 0) return Leaf(i0, j0, k0, mixed, rejected, seen, votes);
    const int size = 1 << level;
    const int i1 = std::min(i0 + size, nx), j1 = std::min(j0 + size, ny), k1 = std::min(k0 + size, nz);

    const int ni = i1 - i0, nj = j1 - j0, nk = k1 - k0;
    // Ball around the cell's voxel centres (not its faces: the voxel rule only looks at centres).
    const float X = ox + 0.5f * float(i0 + i1) * s, Y = oy + 0.5f * float(j0 + j1) * s, Z = oz + 0.5f * float(k0 + k1) * s;
    const float radius =
        0.5f * s * std::sqrt(float((ni - 1) * (ni - 1) + (nj - 1) * (nj - 1) + (nk - 1) * (nk - 1))) * 1.00001f + 1e-6f;
    int rejects = __builtin_popcountll(rejected);
    for (Mask m = mixed; m; m &= m - 1) {
      const int c = __builtin_ctzll(m);
      const Mask bit = Mask(1) << c;
      switch (views[c].VoteCell(X, Y, Z, radius)) {
        case kCellAcceptAll:
          ++seen;
          mixed &= ~bit;
          break;
        case kCellRejectAll:
          if (++rejects > rule.max_rejections) return;
          ++seen;
          rejected |= bit;
          mixed &= ~bit;
          break;
        case kCellUnseenAll:
          mixed &= ~bit;
          break;
        case kCellMixed:
          break;
      }
    }
    if (seen + __builtin_popcountll(mixed) < rule.min_views) return;
    if (!mixed) {
      if (seen < rule.min_views) return;
      for (int k = k0; k < k1; ++k)
        for (int j = j0; j < j1; ++j) std::memset(occ + grid.Index(i0, j, k), 1, std::size_t(ni));
      const std::int64_t count = std::int64_t(ni) * nj * nk;
      for (Mask m = rejected; m; m &= m - 1) votes.against[__builtin_ctzll(m)] += count;
      votes.Add(i0, j0, k0, i1 - 1, j1 - 1, k1 - 1);
      return;
    }
    const int half = size >> 1;
    for (int dz = 0; dz < 2; ++dz) {
      const int ck = k0 + dz * half;
      if (ck >= nz) break;
      for (int dy = 0; dy < 2; ++dy) {
        const int cj = j0 + dy * half;
        if (cj >= ny) break;
        for (int dx = 0; dx < 2; ++dx) {
          const int ci = i0 + dx * half;
          if (ci >= nx) break;
          Visit(ci, cj, ck, level - 1, mixed, rejected, seen, votes);
        }
      }
    }
  }

  // One voxel: the undecided cameras vote with the exact voxel rule (as in the dense carver).
  void Leaf(int i, int j, int k, Mask mixed, Mask rejected, int seen, Votes& votes) const {
    const float X = ox + (float(i) + 0.5f) * s, Y = oy + (float(j) + 0.5f) * s, Z = oz + (float(k) + 0.5f) * s;
    int rejects = __builtin_popcountll(rejected);
    for (Mask m = mixed; m; m &= m - 1) {
      const int c = __builtin_ctzll(m);
      const VoxelVote v = views[c].VoteVoxel(X, Y, Z);
      if (v == kVoteReject) {
        if (++rejects > rule.max_rejections) return;
        rejected |= Mask(1) << c;
      }
      seen += v != kVoteUnseen;
    }
    if (seen < rule.min_views) return;
    occ[grid.Index(i, j, k)] = 1;
    for (Mask m = rejected; m; m &= m - 1) ++votes.against[__builtin_ctzll(m)];
    votes.Add(i, j, k, i, j, k);
  }
};

}  // namespace

CarveVotes CarveOctree(const VoxelGrid& grid, const std::vector<SilhouetteView>& views, const CarveRule& rule,
                       int top_cell_voxels) {
  if (views.size() > std::size_t(kMaxViews))
    throw InputError("the octree carver handles at most 64 cameras, the rig has " + std::to_string(views.size()));
  if (top_cell_voxels < 2 || (top_cell_voxels & (top_cell_voxels - 1)) != 0)
    throw InputError("top_cell_voxels must be a power of two >= 2, not " + std::to_string(top_cell_voxels));
  const int nv = int(views.size());
  CarveVotes out;
  out.occupancy.grid = grid;
  out.occupancy.occupied.assign(std::size_t(grid.Count()), 0);
  out.votes_against.assign(std::size_t(nv), 0);
  int level = 0;
  while ((1 << level) < top_cell_voxels) ++level;
  const Octree tree{grid,
                    views,
                    rule,
                    out.occupancy.occupied.data(),
                    float(grid.origin.x()),
                    float(grid.origin.y()),
                    float(grid.origin.z()),
                    float(grid.voxel_size),
                    grid.dims.x(),
                    grid.dims.y(),
                    grid.dims.z()};
  const Mask all = nv == 64 ? ~Mask(0) : (Mask(1) << nv) - 1;
  const int tx = (grid.dims.x() + top_cell_voxels - 1) / top_cell_voxels;
  const int ty = (grid.dims.y() + top_cell_voxels - 1) / top_cell_voxels;
  const int tz = (grid.dims.z() + top_cell_voxels - 1) / top_cell_voxels;
  tbb::combinable<Votes> votes([] { return Votes{}; });
  tbb::parallel_for(tbb::blocked_range<int>(0, tx * ty * tz, 1), [&](const tbb::blocked_range<int>& r) {
    Votes& mine = votes.local();
    for (int c = r.begin(); c < r.end(); ++c) {
      const int ci = c % tx, cj = (c / tx) % ty, ck = c / (tx * ty);
      tree.Visit(ci * top_cell_voxels, cj * top_cell_voxels, ck * top_cell_voxels, level, all, 0, 0, mine);
    }
  });
  Eigen::Vector3i lo(INT32_MAX, INT32_MAX, INT32_MAX), hi(-1, -1, -1);
  votes.combine_each([&](const Votes& v) {
    for (int c = 0; c < nv; ++c) out.votes_against[c] += v.against[c];
    out.occupied += v.occupied;
    lo = lo.cwiseMin(v.lo);
    hi = hi.cwiseMax(v.hi);
  });
  if (out.occupied > 0) {
    out.lo = lo;
    out.hi = hi;
  }
  return out;
}

}  // namespace hullcap
