// The frame runner's options on a hullcap command line, so every per-frame command offers the same
// ones: --mpi, --chunk, --max-chunk, --threads, --coordinator-only, --recompute, --recompute-flagged,
// --progress. Header-only (CLI11 is header-only too); call ApplyRunFlags after parsing.
#pragma once

#include "studio_app/distributed/frame_runner.h"

#include <CLI/CLI.hpp>

#include <memory>
#include <string>

namespace hullcap::distributed {

struct RunFlags {
  RunOptions options;
  std::string mpi = "auto";
  bool coordinator_only = false;
};

inline void AddRunFlags(CLI::App* cmd, RunFlags* f) {
  cmd->add_option("--mpi", f->mpi, "auto: MPI when launched by mpirun/srun; on: always (singleton); off: never")
      ->capture_default_str();
  cmd->add_option("--chunk", f->options.chunk_frames, "Frames per chunk handed to a rank (0: guided)")
      ->capture_default_str();
  cmd->add_option("--max-chunk", f->options.max_chunk_frames, "Largest guided chunk")->capture_default_str();
  cmd->add_option("--threads", f->options.threads_per_rank,
                  "Threads per rank (0: the node's cores shared among its ranks)")
      ->capture_default_str();
  cmd->add_flag("--coordinator-only", f->coordinator_only, "Rank 0 only hands out frames and computes none");
  cmd->add_flag("--recompute", f->options.recompute, "Compute every frame again, valid or not");
  cmd->add_flag("--recompute-flagged", f->options.recompute_flagged, "Compute again the frames an earlier run flagged");
  cmd->add_option("--progress", f->options.progress_seconds, "Seconds between progress lines (0: none)")
      ->capture_default_str();
}

// The options as parsed; throws InputError for a bad --mpi value.
inline RunOptions ApplyRunFlags(const RunFlags& f) {
  RunOptions o = f.options;
  o.mpi = ParseMpiMode(f.mpi);
  o.coordinator_works = !f.coordinator_only;
  return o;
}

}  // namespace hullcap::distributed
