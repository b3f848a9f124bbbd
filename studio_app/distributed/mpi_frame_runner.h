// The MPI path of RunFrameTasks (frame_runner.h describes the protocol). Built only with
// HULLCAP_WITH_MPI; MPI's headers stay inside mpi_frame_runner.cpp.
#pragma once

#include "studio_app/distributed/frame_runner.h"
#include "studio_app/distributed/shared_work.h"

#include <vector>

namespace hullcap::distributed {

// Initialises MPI on first use (MPI_Finalize runs at process exit). Every rank of MPI_COMM_WORLD must
// call it with the same tasks and frames.
RunSummary RunFrameTasksWithMpi(const std::vector<TaskFrames>& tasks, const RunOptions& options);

// The MPI path of BuildOnceAndShare (shared_work.h); initialises MPI on first use.
std::vector<std::string> BuildOnceAndShareWithMpi(int count, const ItemBuilder& build, const RunOptions& options);

}  // namespace hullcap::distributed
