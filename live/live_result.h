// What a live run reports (live_pipeline.h): counts, throughput, latency and where the time goes;
// `hullcap live --stats` writes it as JSON (docs/live.md).
#pragma once

#include <string>
#include <vector>

namespace hullcap::live {

// A sample of durations in milliseconds, summarised.
struct MsFigures {
  int count = 0;
  double mean = 0, p50 = 0, p95 = 0, max = 0;
};
// Nearest-rank percentiles of `ms` (any order); all zero for an empty sample.
MsFigures Summarise(std::vector<double> ms);

struct LiveResult {
  int frames_in = 0;         // framesets handed to the pipeline
  int frames_processed = 0;  // went through all three stages (ok or flagged)
  int frames_dropped = 0;    // refused whole at the entrance (queue full)
  int frames_flagged = 0;    // processed, but the fit was not ok (poor, failed, or a stage threw)
  double duration_s = 0;     // from the pipeline's start to the last frame out
  double fps = 0;            // frames_processed per wall-clock second of duration_s
  MsFigures latency_ms;      // capture timestamp -> pose ready, per processed frame
  MsFigures key_ms, carve_ms, track_ms;  // per stage and processed frame (key includes the silhouettes)
  int cameras = 0;           // of the framesets (with an image)
  int width = 0, height = 0; // of the first camera image
  double voxel_size = 0;     // metres
  std::string ToJson() const;
  std::string Summary() const;  // a few lines for the operator
};

}  // namespace hullcap::live
