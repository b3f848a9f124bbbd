// Per-session work done once for a whole job instead of in every rank: before the frames start, each
// rank builds a share of a stage's models (the keyer's per-camera models: clean-plate statistics and
// auto-tuning) and every rank receives every item's bytes. Alone (no MPI) the build simply runs here.
#pragma once

#include "studio_app/distributed/frame_runner.h"

#include <functional>
#include <string>
#include <vector>

namespace hullcap::distributed {

// True when RunFrames with these options spreads the frames over MPI ranks (built with MPI and
// launched by mpirun / srun, or --mpi on).
bool UsesMpi(const RunOptions& options);

// build(items) returns one byte string per item given, in that order; it may use TBB inside.
using ItemBuilder = std::function<std::vector<std::string>(const std::vector<int>& items)>;

// Items 0..count-1 are divided among the ranks (rank r builds r, r + ranks, r + 2 ranks, ...; with
// more ranks than items the extra ranks build nothing), each rank builds its share with its share of
// the node's threads (as RunFrames would give it), and every rank returns every item's bytes in item
// order. Waiting for the other ranks polls with sleeps. Every rank must call it with the same count
// and options, before RunFrames. When build throws on any rank, every rank throws InputError with
// that sentence (the first in item order), so none is left waiting. Without MPI: build(all items).
std::vector<std::string> BuildOnceAndShare(int count, const ItemBuilder& build, const RunOptions& options);

}  // namespace hullcap::distributed
